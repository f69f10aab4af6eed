"""The parts of the command line (:mod:`normlab.cli`, whose docstring describes every command).

:mod:`~normlab.commands.exit_status` says how a command ends (exit statuses, SIGTERM taken as
Ctrl-C, the one line on stderr); :mod:`~normlab.commands.parser` reads the flags;
:mod:`~normlab.commands.sweep` and :mod:`~normlab.commands.study` run ``normlab sweep`` and
``normlab study``. ``normlab reproduce`` and ``normlab figure`` run in :mod:`normlab.cli` itself.
"""
