"""``python -m armcontrol`` runs the command line."""

from .cli import entry

entry()
