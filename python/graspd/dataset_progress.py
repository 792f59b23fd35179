"""Progress of a dataset run (docs/dataset.md#progress): a live bar on a terminal (rich), one
line per finished unit otherwise, only failures and the final line with quiet=True."""

from __future__ import annotations

import sys
import time


def _eta(s):
    if s is None:
        return "--"
    s = int(round(s))
    return f"{s // 3600}:{s // 60 % 60:02d}:{s % 60:02d}" if s >= 3600 else f"{s // 60}:{s % 60:02d}"


class Progress:
    """total: units of the run; done / failed / accepted: what earlier runs left (counted in
    the bar, not in the rate). update(unit, result) after each unit."""

    def __init__(self, total, done=0, failed=0, accepted=0, quiet=False, stream=None, bar=None):
        self.stream = stream or sys.stderr
        self.total, self.done, self.failed, self.accepted = total, done, failed, accepted
        self.quiet = quiet
        self.t0 = time.monotonic()
        self.new_done = 0
        self.new_accepted = 0
        self._bar = None
        use_bar = (not quiet and getattr(self.stream, "isatty", lambda: False)()) if bar is None else bar
        if use_bar:
            try:
                self._start_bar()
            except ModuleNotFoundError:  # rich is in the dataset extra; lines without it
                self._bar = None

    def _start_bar(self):
        from rich.console import Console
        from rich.progress import BarColumn, Progress as RichProgress, TextColumn

        self._bar = RichProgress(TextColumn("units"), BarColumn(), TextColumn("{task.fields[text]}"),
                                 console=Console(file=self.stream), transient=False, refresh_per_second=4)
        self._task = self._bar.add_task("units", total=self.total, completed=self.done + self.failed,
                                        text=self._text())
        self._bar.start()

    # -- figures ------------------------------------------------------------------------------
    def rate_per_min(self):
        el = time.monotonic() - self.t0
        return 60.0 * self.new_accepted / el if el > 0 else 0.0

    def eta_s(self):
        el = time.monotonic() - self.t0
        left = self.total - self.done - self.failed
        return el * left / self.new_done if self.new_done else None

    def _text(self):
        return (f"{self.done + self.failed}/{self.total} ({self.failed} failed)  {self.accepted} grasps accepted  "
                f"{self.rate_per_min():.1f}/min  ETA {_eta(self.eta_s())}")

    def log(self, msg):
        if self._bar is not None:
            self._bar.console.print(msg, markup=False, highlight=False)
        else:
            print(msg, file=self.stream, flush=True)

    def update(self, unit, res):
        if res["ok"]:
            self.done += 1
            self.new_done += 1
            self.accepted += res["accepted"]
            self.new_accepted += res["accepted"]
            line = (f"[{self.done + self.failed}/{self.total}] {unit['key']}: {res['accepted']}/{res['grasps']} "
                    f"accepted ({sum(res['timings_s'].values()):.1f} s)")
        else:
            self.failed += 1
            self.new_done += 1
            line = f"[{self.done + self.failed}/{self.total}] {unit['key']}: FAILED: {res['error']}"
        if self._bar is not None:
            self._bar.update(self._task, completed=self.done + self.failed, text=self._text())
            if not res["ok"]:
                self.log(line)
        elif not self.quiet or not res["ok"]:
            self.log(line)

    def stop(self):
        """Stop the live bar (an interrupted run); close() stops it too."""
        if self._bar is not None:
            self._bar.stop()
            self._bar = None

    def close(self, final: str):
        if self._bar is not None:
            self._bar.update(self._task, text=self._text())
            self._bar.stop()
            self._bar = None
        print(final, file=self.stream, flush=True)
