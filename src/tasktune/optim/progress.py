"""One progress display for every long run (optimizations, recordings, trainings, evaluations,
benchmarks, soaks): a label, the bar, done of total, a status where the run has one, the time elapsed
and the ETA; disabled for --json output."""

from __future__ import annotations

from typing import Iterable, Iterator, TypeVar

T = TypeVar("T")


def progress_bar(label: str = "{task.description}", enabled: bool = True, status: bool = False):
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn, TimeRemainingColumn

    columns = [TextColumn(label), BarColumn(), MofNCompleteColumn()]
    if status:
        columns.append(TextColumn("{task.fields[status]}"))
    return Progress(*columns, TimeElapsedColumn(), TimeRemainingColumn(), disable=not enabled)


def track(items: Iterable[T], label: str, enabled: bool = True) -> Iterator[T]:
    """The items, one by one, with a bar while they are consumed."""
    items = list(items)
    with progress_bar(enabled=enabled) as bar:
        job = bar.add_task(label, total=len(items))
        for item in items:
            yield item
            bar.advance(job)


class LiveProgress:
    """An optimization's bar: execution count, best reward, centered / inserted so far."""

    def __init__(self, budget: int, label: str, enabled: bool = True):
        self.progress = progress_bar(enabled=enabled, status=True)
        self.task = self.progress.add_task(label, total=budget, status="")
        self.best = float("-inf")

    def __enter__(self):
        self.progress.__enter__()
        return self

    def __exit__(self, *exc):
        self.progress.__exit__(*exc)

    def __call__(self, record, records) -> None:
        self.best = max(self.best, record.task.reward)
        centered = sum(r.task.centered for r in records)
        inserted = sum(r.task.inserted for r in records)
        self.progress.update(self.task, completed=len(records),
                             status=f"best {self.best:+.4f}  centered {centered}  inserted {inserted}")
