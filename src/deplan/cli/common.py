"""What the subcommands share: exit statuses.

Each subcommand of ``deplan`` is one module of :mod:`deplan.cli`, with ``NAME``, ``HELP``,
``add_arguments(parser)`` and ``run(args, console) -> exit status``; commands never
import each other (shared helpers live in :mod:`deplan.cli.live_view` and here)."""

EXIT_OK, EXIT_NOT_REACHED, EXIT_BAD_INPUT = 0, 1, 2


def progress_bar(label: str, console, counted: bool = False):
    """A transient rich progress bar: ``label``, the bar, ``done/total`` when ``counted``,
    the task's description and the time elapsed."""
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    columns = [TextColumn(label), BarColumn()]
    if counted:
        columns.append(MofNCompleteColumn())
    columns += [TextColumn("{task.description}"), TimeElapsedColumn()]
    return Progress(*columns, console=console, transient=True)
