"""The subcommands of ``deplan``: one module each, with ``NAME``, ``HELP``,
``add_arguments(parser)`` and ``run(args, console) -> exit status``."""

EXIT_OK, EXIT_NOT_REACHED, EXIT_BAD_INPUT = 0, 1, 2
