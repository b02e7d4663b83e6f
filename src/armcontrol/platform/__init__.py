"""The chapter-10 platform: the same controller object on a simulated or a real robot.

Objects with a lifecycle (``objects``), built from one configuration by class name
(``manager``), a hardware interface with one file per backend (``hardware/``), the real-time
servo loop (``loop``), the motion queue (``motion``), safety and error management (``safety``),
the crash-safe log (``log``) and the control socket (``control_socket``). See DESIGN.md,
"The platform (chapter 10)", and the book's chapter 10 (notes-ch9-10-app.md §3).
"""
