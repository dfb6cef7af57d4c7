"""A dataset's statistics: label balance, certainty, problems without a feasible skeleton, plan lengths,
time per part, and the label noise of first-solution labels against real refinement."""

import statistics
from collections import Counter
from collections.abc import Iterable
from dataclasses import dataclass
from typing import Any

from pigi_sapien.data.record import ProblemRecord
from pigi_sapien.data.settings import CERTAINTIES

PARTS = ("scene", "search", "refinement", "bind")  # the order the time shares are printed in


@dataclass(frozen=True)
class ProblemSummary:
    """What the statistics need of one problem (kept in memory while a dataset grows)."""

    seed: int
    labels: tuple[int, ...]
    certainties: tuple[str, ...]
    plan_length: int | None  # of the shortest feasible skeleton
    seconds: tuple[tuple[str, float], ...]
    peak_rss_mb: float
    code: str
    remembered_seconds: float = 0.0  # refinement time shared prefixes saved
    by_ending: tuple[tuple[str, int, float], ...] = ()  # (how refinement ended, skeletons, seconds)

    @staticmethod
    def of(record: ProblemRecord) -> "ProblemSummary":
        plan = record.plan
        length = int(plan["skeleton"]["length"]) if plan is not None else None
        seconds = record.run.get("seconds", {})
        return ProblemSummary(
            record.seed,
            tuple(s.label for s in record.labels),
            tuple(s.certainty for s in record.labels),
            length,
            tuple(sorted((str(k), float(v)) for k, v in seconds.items())),
            float(record.run.get("peak_rss_mb", 0.0)),
            str(record.run.get("code", "")),
            float(record.run.get("remembered_seconds", 0.0)),
            _by_ending(record),
        )


def _by_ending(record: ProblemRecord) -> tuple[tuple[str, int, float], ...]:
    seconds = list(record.run.get("skeleton_seconds", []))
    if len(seconds) != len(record.labels):
        return ()  # no per-skeleton times recorded
    found: dict[str, tuple[int, float]] = {}
    for label, took in zip(record.labels, seconds, strict=True):
        key = label.ended or "bound"
        n, total = found.get(key, (0, 0.0))
        found[key] = (n + 1, total + float(took))
    return tuple((k, n, t) for k, (n, t) in sorted(found.items()))


def label_counts(summaries: Iterable[ProblemSummary]) -> dict[str, Any]:
    """Counts that depend on the labels only (the manifest holds them; equal for equal labels)."""
    rows = list(summaries)
    labels = [x for s in rows for x in s.labels]
    certainty = Counter(c for s in rows for c in s.certainties)
    lengths = Counter(s.plan_length for s in rows if s.plan_length is not None)
    positives = sum(labels)
    return {
        "problems": len(rows),
        "skeletons": len(labels),
        "positives": positives,
        "negatives": len(labels) - positives,
        "positive_share": round(positives / len(labels), 4) if labels else 0.0,
        "certainty": {c: certainty.get(c, 0) for c in CERTAINTIES},
        "problems_without_feasible": sum(1 for s in rows if not any(s.labels)),
        "plan_length_histogram": {str(k): lengths[k] for k in sorted(lengths)},
    }


def timing(summaries: Iterable[ProblemSummary]) -> dict[str, Any]:
    """Seconds per part (scene sampling, search, refinement and binding by action kind), per problem."""
    rows = list(summaries)
    parts: Counter[str] = Counter()
    totals = []
    for s in rows:
        got = dict(s.seconds)
        parts.update(got)
        totals.append(sum(v for k, v in got.items() if not k.startswith("bind ")))
    whole = sum(totals)
    endings: dict[str, list[float]] = {}
    for s in rows:
        for key, n, seconds in s.by_ending:
            tally = endings.setdefault(key, [0.0, 0.0])
            tally[0] += n
            tally[1] += seconds
    refined = sum(t for _, t in endings.values())
    refinement = parts.get("refinement", 0.0)
    saved = sum(s.remembered_seconds for s in rows)
    return {
        # Of the refinement time without sharing (what was spent plus what recalled attempts first took).
        "shared_prefix_saving": round(saved / (refinement + saved), 3) if refinement + saved else 0.0,
        "median_problem_seconds": round(statistics.median(totals), 2) if totals else 0.0,
        "problems_per_core_hour": round(3600 * len(totals) / whole, 1) if whole else 0.0,
        "share": {k: round(v / whole, 3) for k, v in sorted(parts.items())} if whole else {},
        # Refinement time by how skeletons ended: share of the time, skeletons, mean seconds each.
        "by_ending": {
            k: {"share": round(t / refined, 3), "skeletons": int(n), "mean_seconds": round(t / n, 2)}
            for k, (n, t) in sorted(endings.items())
            if refined and n
        },
        "peak_rss_mb_max": round(max((s.peak_rss_mb for s in rows), default=0.0), 1),
        "code_versions": sorted({s.code for s in rows if s.code}),
    }


def label_noise(solutions: Iterable[ProblemRecord], refined: dict[int, ProblemRecord]) -> dict[str, Any]:
    """How many of the first-solution labels' 0s real refinement binds, on the problems both datasets hold in
    the same scene (a seed settled on another machine can be another scene: `pigi generate --scenes`)."""
    zeros = bound_zeros = feasible = feasible_zero = problems = other_scene = 0
    for record in solutions:
        other = refined.get(record.seed)
        if other is None:
            continue
        if other.spec_json != record.spec_json:
            other_scene += 1
            continue
        truth = {s.skeleton.canonical(): s.label for s in other.labels}
        problems += 1
        for s in record.labels:
            real = truth.get(s.skeleton.canonical())
            if real is None:
                continue
            feasible += real
            if s.label == 0:
                zeros += 1
                bound_zeros += real
                feasible_zero += real
    return {
        "problems": problems,
        "problems_in_another_scene": other_scene,  # left out
        "zero_labels": zeros,
        "zero_labels_refinement_binds": bound_zeros,
        "noise_share_of_zeros": round(bound_zeros / zeros, 4) if zeros else 0.0,
        "feasible_skeletons": feasible,
        "feasible_labelled_zero_share": round(feasible_zero / feasible, 4) if feasible else 0.0,
    }


def table(counts: dict[str, Any], time: dict[str, Any]) -> str:
    """The statistics as an aligned text table."""
    rows = [
        ("problems", counts["problems"]),
        ("skeletons", counts["skeletons"]),
        ("feasible (label 1)", f"{counts['positives']} ({100 * counts['positive_share']:.1f}%)"),
        ("infeasible (label 0)", counts["negatives"]),
        *((f"  certainty {c}", n) for c, n in counts["certainty"].items()),
        ("problems without a feasible skeleton", counts["problems_without_feasible"]),
        (
            "shortest plan length: problems",
            ", ".join(f"{k}: {v}" for k, v in counts["plan_length_histogram"].items()) or "-",
        ),
        ("median seconds per problem", time["median_problem_seconds"]),
        ("problems per core-hour", time["problems_per_core_hour"]),
        *(
            (f"  time share {k}" if not k.startswith("bind ") else f"    of which {k}", f"{100 * v:.1f}%")
            for k, v in sorted(time["share"].items(), key=lambda kv: (PARTS.index(kv[0].split()[0]), kv[0]))
        ),
        *(
            (f"  skeletons ending {k}", f"{v['skeletons']}, {100 * v['share']:.1f}% of the time, {v['mean_seconds']} s")
            for k, v in time["by_ending"].items()
        ),
        ("refinement time shared prefixes saved", f"{100 * time['shared_prefix_saving']:.1f}%"),
        ("peak memory per worker (MB)", time["peak_rss_mb_max"]),
        ("code", ", ".join(time["code_versions"]) or "-"),
    ]
    width = max(len(str(k)) for k, _ in rows)
    return "\n".join(f"{k:<{width}}  {v}" for k, v in rows)


def markdown_rows(datasets: list[tuple[str, list[ProblemSummary]]]) -> list[str]:
    """One Markdown table row per dataset: the figures `training/README.md` lists."""
    out = [
        "| dataset | problems | skeletons | feasible | refuted / budget / uncertain 0s | no feasible | median s |",
        "|---|---|---|---|---|---|---|",
    ]
    for name, rows in datasets:
        c, t = label_counts(rows), timing(rows)
        sure = c["certainty"]
        out.append(
            f"| {name} | {c['problems']} | {c['skeletons']} | {c['positives']} ({100 * c['positive_share']:.1f}%) "
            f"| {sure['refuted']} / {sure['budget']} / {sure['uncertain']} | {c['problems_without_feasible']} "
            f"| {t['median_problem_seconds']} |"
        )
    return out
