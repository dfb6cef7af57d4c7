"""Results, figures and one offline HTML report (it shows the figures and GIFs beside it by relative path:
keep the folder together), rebuilt from an evaluation folder's problem files
(`pigi eval report DIR` reruns only this). Figures in the paper's style: runtime per test set and planner
with solved counts and spread (its Figures 3 and 4), false positives per problem, and the learned models'
classification (its Figure 5)."""

import csv
import html
import io
import json
from pathlib import Path
from typing import Any

from pigi_sapien.eval.folder import GIFS, EvalFolder, write_atomic
from pigi_sapien.eval.rows import COLUMNS, Row
from pigi_sapien.eval.summary import ALL, Cell, Classification, cells, classification


def ordered_problems(folder: EvalFolder) -> list[tuple[tuple[str, int], list[Row]]]:
    """Every evaluated problem with its rows, in the experiment's order of test sets, then by seed."""
    done = folder.done()
    sets = list(folder.identity.get("experiment", {}).get("sets", []))
    keys = sorted(done, key=lambda k: (sets.index(k[0]) if k[0] in sets else len(sets), k))
    return [(key, done[key]) for key in keys]


def write_report(folder: EvalFolder) -> dict[str, Path]:
    problems = ordered_problems(folder)
    rows = [r for _, rs in problems for r in rs]
    extras = [folder.read_extra(*key) for key, _ in problems]
    table = cells(rows)
    metrics = classification(extras)
    commands = [
        f"{r.get('command') or '(command not recorded)'}   # {r.get('evaluated')} problems in {r.get('minutes')} min, "
        f"{r.get('workers') or 'default'} workers, code {r.get('code')}"
        for r in folder.runs()
    ]
    codes = sorted({str(e.get("code", "")) for e in extras})
    machines = sorted({str(e.get("machine", "")) for e in extras})
    out = {"csv": folder.root / "results.csv", "json": folder.root / "results.json"}
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(COLUMNS)
    for row in rows:
        writer.writerow([getattr(row, c) for c in COLUMNS])
    write_atomic(out["csv"], buffer.getvalue())
    summary = {
        "identity": folder.identity,
        "code": codes,
        "machines": machines,
        "commands": commands,
        "summary": [c.to_json() for c in table],
        "classification": [m.to_json() for m in metrics],
        "rows": [r.to_json() for r in rows],
    }
    write_atomic(out["json"], json.dumps(summary, indent=1) + "\n")
    figures = folder.root / "figures"
    figures.mkdir(exist_ok=True)
    pictures = {}
    if rows:
        pictures["runtime"] = _runtime_figure(table, figures / "runtime.png")
        pictures["false_positives"] = _false_positive_figure(table, figures / "false_positives.png")
    if metrics:
        pictures["classification"] = _classification_figure(metrics, figures / "classification.png")
    out["html"] = folder.root / "report.html"
    write_atomic(out["html"], _html(folder, table, metrics, pictures, commands, codes, machines))
    return out


def markdown_table(table: list[Cell], sets: tuple[str, ...] = (ALL,)) -> str:
    """The summary rows of `sets` as a Markdown table (the README's results section)."""
    lines = [
        "| test set | planner | refinement | solved | mean s | median s | / Baseline | false positives | plan length |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for c in table:
        if c.set in sets:
            lines.append(
                f"| {c.set} | {c.planner} | {c.refinement} | {c.solved}/{c.problems} | {c.mean_seconds:.2f} | "
                f"{c.median_seconds:.2f} | {_ratio(c.vs_baseline)} | {c.false_positives:.1f} | "
                f"{'' if c.plan_length is None else f'{c.plan_length:.1f}'} |"
            )
    return "\n".join(lines)


def _ratio(x: float | None) -> str:
    return "" if x is None else f"{x:.2f}x"


def _plt() -> Any:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _save(fig: Any, path: Path) -> Path:
    plt = _plt()
    buffer = io.BytesIO()
    fig.tight_layout()
    fig.savefig(buffer, format="png", dpi=90)
    plt.close(fig)
    write_atomic(path, buffer.getvalue())
    return path


def _series(table: list[Cell]) -> tuple[list[str], float, list[tuple[str, list[float], list[Cell]]]]:
    """The test sets on the x axis, the bar width, and per (planner, refinement) its label, bar positions
    and cells: one group of bars per test set."""
    sets = list(dict.fromkeys(c.set for c in table))
    runs = list(dict.fromkeys((c.planner, c.refinement) for c in table))
    index = {(c.set, c.planner, c.refinement): c for c in table}
    width = 0.8 / max(1, len(runs))
    out = []
    for j, (planner, refinement) in enumerate(runs):
        points = [(i, index[(s, planner, refinement)]) for i, s in enumerate(sets) if (s, planner, refinement) in index]
        name = planner if refinement in ("ours", "recorded") else f"{planner} ({refinement})"
        xs = [i + (j - (len(runs) - 1) / 2) * width for i, _ in points]
        out.append((name, xs, [c for _, c in points]))
    return sets, width, out


def _axes(sets: list[str], runs: int, height: float) -> tuple[Any, Any]:
    return _plt().subplots(figsize=(max(6.0, 1.3 * len(sets) * max(1, runs) / 3), height))


def _runtime_figure(table: list[Cell], path: Path) -> Path:
    sets, width, series = _series(table)
    fig, axis = _axes(sets, len(series), 4)
    for name, xs, group in series:
        bars = axis.bar(xs, [c.mean_seconds for c in group], width, label=name)
        # the spread: the middle half of the problems (a line from the first to the third quartile), the median
        axis.vlines(xs, [c.q25_seconds for c in group], [c.q75_seconds for c in group], color="black", lw=1)
        axis.scatter(xs, [c.median_seconds for c in group], color="black", s=6, zorder=3)
        for bar, c in zip(bars, group, strict=True):
            axis.annotate(f"{c.solved}/{c.problems}", (bar.get_x() + bar.get_width() / 2, 0), ha="center",
                          va="bottom", fontsize=6, rotation=90, xytext=(0, 2), textcoords="offset points")  # fmt: skip
    axis.set_xticks(range(len(sets)), sets, rotation=25, ha="right", fontsize=8)
    axis.set_ylabel("planning seconds")
    axis.set_title("runtime: bar mean, dot median, line quartiles; labels: solved / solvable problems", fontsize=9)
    axis.legend(fontsize=7)
    return _save(fig, path)


def _false_positive_figure(table: list[Cell], path: Path) -> Path:
    sets, width, series = _series(table)
    fig, axis = _axes(sets, len(series), 3.5)
    for name, xs, group in series:
        axis.bar(xs, [c.false_positives for c in group], width, label=name)
    axis.set_xticks(range(len(sets)), sets, rotation=25, ha="right", fontsize=8)
    axis.set_ylabel("false positives per problem")
    axis.set_yscale("symlog", linthresh=1)
    axis.legend(fontsize=7)
    return _save(fig, path)


def _classification_figure(metrics: list[Classification], path: Path) -> Path:
    plt = _plt()
    models = list(dict.fromkeys(m.model for m in metrics if m.set == ALL))
    fig, axis = plt.subplots(figsize=(max(5.0, 1.2 * len(models)), 3.5))
    overall = {m.model: m for m in metrics if m.set == ALL}
    xs = range(len(models))
    axis.bar([x - 0.2 for x in xs], [overall[m].auroc for m in models], 0.4, label="AUROC, all labels")
    axis.bar([x + 0.2 for x in xs], [overall[m].certain_auroc for m in models], 0.4, label="AUROC, certain labels")
    axis.set_xticks(list(xs), [_short(m) for m in models], rotation=25, ha="right", fontsize=8)
    axis.set_ylim(0.5, 1.0)
    axis.legend(fontsize=7)
    axis.set_title("classification over the test sets")
    return _save(fig, path)


def _short(model: str) -> str:
    parts = Path(model).parts
    return "/".join(parts[-3:-1]) if len(parts) >= 3 else model


def _html(
    folder: EvalFolder,
    table: list[Cell],
    metrics: list[Classification],
    pictures: dict[str, Path],
    commands: list[str],
    codes: list[str],
    machines: list[str],
) -> str:
    e = folder.identity.get("experiment", {})
    esc = html.escape
    parts = [
        "<!doctype html><html><head><meta charset='utf-8'>",
        f"<title>pigi eval: {esc(str(e.get('name', '')))}</title>",
        "<style>body{font-family:sans-serif;max-width:1100px;margin:auto}table{border-collapse:collapse;"
        "font-size:13px}td,th{border:1px solid #ccc;padding:2px 6px;text-align:right}"
        "td:first-child,td:nth-child(2){text-align:left}.slow{background:#fdd}</style></head><body>",
        f"<h1>{esc(str(e.get('name', '')))} ({esc(str(e.get('mode', '')))})</h1>",
        f"<p>{esc(str(e.get('description', '')))}</p>",
        "<h2>How it was made</h2><pre>" + esc("\n".join(commands)) + "</pre>",
        f"<p>code: {esc(', '.join(codes))}<br>machine: {esc('; '.join(machines))}</p>",
        "<p>Means over the problems whose test set records a feasible skeleton; an unsolved problem counts with "
        "the time it used. Rows where a planner is slower than Baseline are shaded.</p>",
    ]
    if e.get("mode") == "replay":
        parts.append(
            "<p>Replay: seconds are the refinement effort the test set recorded for each skeleton the ordering "
            "refines (binder samples too). Bias: effort was recorded in Baseline's order with shared prefixes "
            "remembered, so a skeleton whose prefix an earlier one bound cost less than it would first in "
            "another order; a problem whose recorded batch holds no feasible skeleton the ordering reaches "
            "counts as unsolved, where live planning would search a next batch.</p>"
        )
    for name in ("runtime", "false_positives", "classification"):
        if name in pictures:
            source = pictures[name].relative_to(folder.root).as_posix()
            parts.append(f"<h2>{name.replace('_', ' ')}</h2><img src='{esc(source)}'>")
    gifs = sorted((folder.root / GIFS).glob("*.gif")) if (folder.root / GIFS).is_dir() else []
    if gifs:
        parts.append("<h2>Solutions</h2>")
        for gif in gifs:
            source = gif.relative_to(folder.root).as_posix()
            parts.append(f"<figure style='display:inline-block'><img src='{esc(source)}' width='256'>"
                         f"<figcaption>{esc(gif.stem)}</figcaption></figure>")  # fmt: skip
    parts.append("<h2>Per test set and planner</h2><table><tr>")
    head = ["test set", "planner", "refinement", "solved", "mean s", "median s", "/ Baseline", "refined",
            "false positives", "FP s", "plan length", "length / Baseline"]  # fmt: skip
    parts.append("".join(f"<th>{h}</th>" for h in head) + "</tr>")
    for c in table:
        slow = c.vs_baseline is not None and c.vs_baseline > 1.0
        cols = [c.set, c.planner, c.refinement, f"{c.solved}/{c.problems}", f"{c.mean_seconds:.2f}",
                f"{c.median_seconds:.2f}", _ratio(c.vs_baseline), f"{c.refined:.1f}", f"{c.false_positives:.1f}",
                f"{c.false_positive_seconds:.2f}", "" if c.plan_length is None else f"{c.plan_length:.1f}",
                _ratio(c.plan_length_vs_baseline)]  # fmt: skip
        parts.append(f"<tr class='{'slow' if slow else ''}'>" + "".join(f"<td>{esc(x)}</td>" for x in cols) + "</tr>")
    parts.append("</table>")
    if metrics:
        parts.append("<h2>Classification of the recorded labels</h2><table><tr>")
        head = ["test set", "model", "skeletons", "accuracy at 0.5", "AUROC", "certain skeletons", "AUROC certain"]
        parts.append("".join(f"<th>{h}</th>" for h in head) + "</tr>")
        for m in metrics:
            cols = [m.set, _short(m.model), str(m.skeletons), f"{m.accuracy:.3f}", f"{m.auroc:.3f}",
                    str(m.certain_skeletons), f"{m.certain_auroc:.3f}"]  # fmt: skip
            parts.append("<tr>" + "".join(f"<td>{esc(x)}</td>" for x in cols) + "</tr>")
        parts.append("</table>")
    parts.append("</body></html>\n")
    return "\n".join(parts)
