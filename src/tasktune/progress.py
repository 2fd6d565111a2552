"""One progress bar for every long run (recordings, trainings, benchmarks, soaks): a label, the bar,
done of total, time elapsed and the ETA; disabled for --json output."""

from __future__ import annotations


def progress_bar(label: str, enabled: bool = True):
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn, TimeRemainingColumn

    return Progress(TextColumn(label), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn(), TimeRemainingColumn(),
                    disable=not enabled)
