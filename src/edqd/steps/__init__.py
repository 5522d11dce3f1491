"""The workflow's steps, one module per ``edqd`` subcommand (``config-report`` in ``config_report.py``).

Each step module holds a frozen ``Settings`` dataclass, the one place of that step's defaults and allowed ranges
(``edqd.cli`` shows them in its help from there), and one entry function, ``main(args)``, which ``edqd.cli``
dispatches to. A step's module is the root of its import closure (``edqd.stages``), so the workflow reruns a step
when the code it can import changes, not when ``edqd.cli``'s parser or help texts do.

A step module imports only light modules at its top (no pandas, matplotlib or scipy): ``edqd.cli`` imports every
step module to build its parser. ``_common`` holds what every step shares (settings fields, ``--config-json``,
``--out`` names), ``_config`` the run config of the steps that simulate, ``_analysis`` what the analysis steps
share (their settings, the tables they read).
"""
