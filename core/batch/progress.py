"""Terminal progress for a batch: an overall bar with ETA and, per running job, a bar for its
current stage (redrawn in place on a terminal; one line per finished job otherwise).

    p = Progress(jobs_total, stream=sys.stderr)
    p.update(name, stage, fraction)      # from the worker's progress callback / queue
    p.finished(result)                   # a job done, skipped or failed
    p.close()
"""
import sys
import time

# Stages in order with their share of a job's time (BENCHMARKS.md, batch section), for the
# overall bar and the ETA: a job in stage S at fraction f is START[S] + SHARE[S] * f done.
STAGES = (("check", 0.0), ("generate", 0.1), ("body", 0.05), ("render", 0.65), ("sheet", 0.15),
          ("export", 0.05), ("done", 0.0))
SHARE = dict(STAGES)
START = {s: sum(w for _, w in STAGES[:i]) for i, (s, _) in enumerate(STAGES)}
BAR = 20


def bar(fraction, width=BAR):
    n = int(round(max(0.0, min(1.0, fraction)) * width))
    return "#" * n + "-" * (width - n)


def clock(seconds):
    seconds = int(round(seconds))
    return f"{seconds // 60}:{seconds % 60:02d}"


class Progress:
    def __init__(self, total, stream=None):
        self.total = total
        self.stream = stream or sys.stderr
        self.tty = self.stream.isatty()
        self.active = {}            # name -> (stage, fraction)
        self.ended = set()
        self.counts = {"done": 0, "skipped": 0, "failed": 0}
        self.t0 = time.perf_counter()
        self.busy = 0.0             # seconds of finished, non-skipped jobs
        self.ran = 0
        self._lines = 0
        self._last = 0.0

    def update(self, name, stage, fraction):
        if name in self.ended:                  # a late message from a worker
            return
        self.active[name] = (stage, fraction)
        if self.tty and time.perf_counter() - self._last > 0.2:
            self._draw()

    def finished(self, result):
        self.ended.add(result["name"])
        self.active.pop(result["name"], None)
        self.counts[result["status"]] += 1
        if result["status"] != "skipped":
            self.ran += result["status"] == "done"
            self.busy += result.get("seconds", 0.0)
        line = f"{result['name']}: {result['status']}"
        if result["status"] == "failed":
            line += f" ({result['reason']})"
        elif result["status"] == "done":
            line += f" in {result['seconds']:.1f} s"
        self._clear()
        print(f"[{sum(self.counts.values())}/{self.total}] {line}", file=self.stream, flush=True)
        if self.tty:
            self._draw()

    def fraction(self):
        finished = sum(self.counts.values())
        partial = sum(START.get(s, 0.0) + SHARE.get(s, 0.0) * f
                      for s, f in self.active.values())
        return min(1.0, (finished + partial) / max(1, self.total))

    def eta(self):
        """Seconds left: the elapsed time per unit of (non-skipped) work, times what is left."""
        elapsed = time.perf_counter() - self.t0
        done = self.fraction() - self.counts["skipped"] / max(1, self.total)
        if done <= 1e-6:
            return None
        return elapsed / done * (1.0 - self.fraction())

    def _clear(self):
        if self.tty and self._lines:
            self.stream.write(f"\x1b[{self._lines}F\x1b[J")
            self._lines = 0

    def _draw(self):
        self._clear()
        eta = self.eta()
        lines = [f"all  [{bar(self.fraction())}] {sum(self.counts.values())}/{self.total} "
                 f"elapsed {clock(time.perf_counter() - self.t0)}"
                 + (f" eta {clock(eta)}" if eta is not None else "")]
        for name, (stage, f) in sorted(self.active.items()):
            lines.append(f"  {name[:28]:<28} {stage:<8} [{bar(f)}] {int(f * 100):3d}%")
        self.stream.write("\n".join(lines) + "\n")
        self.stream.flush()
        self._lines = len(lines)
        self._last = time.perf_counter()

    def close(self):
        self._clear()

    def summary(self):
        c = self.counts
        return (f"{c['done']} done, {c['skipped']} skipped, {c['failed']} failed in "
                f"{clock(time.perf_counter() - self.t0)}"
                + (f" ({60.0 * self.ran / max(1e-9, time.perf_counter() - self.t0):.1f} jobs a "
                   "minute)" if self.ran else ""))
