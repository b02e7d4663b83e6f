"""The triple-step paper's §4 reproduced (Yu et al. 2020): ``armcontrol example ts-4.1 … ts-4.3``.

:mod:`.setup` holds the set-up and every assumption; :mod:`.reference` the paper's IK-based
joint reference; :mod:`.baseline` the sliding-mode comparison law; :mod:`.verdict` makes a
section's cases and claims a declaration (:mod:`armcontrol.examples.declaration`) and holds the
claim builders the sections share; :mod:`.lemniscate`, :mod:`.helix`, :mod:`.circle` are the
three sections, :mod:`.variants` reruns them under the alternatives the paper leaves open.
"""
