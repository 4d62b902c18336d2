#!/usr/bin/env python3
"""Summarise agglo_bench_builders --benchmark_format=json output (python3 standard library only).

Prints Markdown tables: median build times of heap vs locally-ordered per input with the
locally-ordered / heap speed ratio (t_heap / t_lo, same run), the least-squares growth exponent
of build time in N (slope of log t vs log N over the random-triangle sizes), and the work
counters (best-match queries per element, k-d tree nodes visited and distance evaluations per
query). Usage:

    python3 perf/fit_exponent.py bench.json            # or: ... < bench.json
"""

import json
import math
import re
import sys

BUILDERS = {"heap": "heap", "lo": "locally-ordered"}
NAME = re.compile(r"^bm_(heap|lo)_(random|scene)(?:/(\d+))?/")
TO_MS = {"ns": 1e-6, "us": 1e-3, "ms": 1.0, "s": 1e3}


def load(stream):
    """{(input, N): {builder: {'real', 'cpu', 'reps', 'cv_real', 'cv_cpu', counters...}}}"""
    data = json.load(stream)
    rows = {}
    for b in data["benchmarks"]:
        if b.get("run_type") != "aggregate":
            continue
        m = NAME.match(b["run_name"])
        if not m:
            continue
        builder, kind, n = m.group(1), m.group(2), m.group(3)
        key = ("random", int(n)) if kind == "random" else ("default scene", 0)
        entry = rows.setdefault(key, {}).setdefault(builder, {})
        agg = b["aggregate_name"]
        unit = TO_MS[b.get("time_unit", "ns")]
        if agg == "median":
            entry["real"] = b["real_time"] * unit
            entry["cpu"] = b["cpu_time"] * unit
            entry["reps"] = b.get("repetitions", 0)
            entry["N"] = int(round(b["N"]))
            for c in ("queries_per_elem", "nodes_per_query", "evals_per_query", "heap_pops_per_elem",
                      "chain_steps_per_elem", "items_per_second"):
                if c in b:
                    entry[c] = b[c]
        elif agg == "cv":
            entry["cv_real"] = b["real_time"] * 100
            entry["cv_cpu"] = b["cpu_time"] * 100
    return data.get("context", {}), rows


def fit(points):
    """Least-squares slope and intercept of log t against log N."""
    xs = [math.log(n) for n, _ in points]
    ys = [math.log(t) for _, t in points]
    mx, my = sum(xs) / len(xs), sum(ys) / len(ys)
    sxx = sum((x - mx) ** 2 for x in xs)
    slope = sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sxx
    return slope, my - slope * mx


def size(rows, key):
    """Element count of an input (the N counter; the scene's size is not in its name)."""
    return next(e["N"] for e in rows[key].values() if "N" in e)


DECADES = {10_000, 30_000, 100_000, 300_000, 1_000_000}


def leaf_fill(n, leaf_size=16):
    """Entries per leaf after a median-split build of n entries (KdTreeConfig::leaf_size 16)."""
    leaves = 1
    while n / leaves > leaf_size:
        leaves *= 2
    return n / leaves


def work_units(e, n):
    """Nodes visited plus distance evaluations over the whole build."""
    return e["queries_per_elem"] * n * (e["nodes_per_query"] + e["evals_per_query"])


def short(n):
    """1e4, 3e4, 1.6e5, ... for the size lists."""
    e = int(math.floor(math.log10(n)))
    m = n / 10 ** e
    return f"{m:.3g}e{e}" if m != 1 else f"1e{e}"


def label(key):
    return f"random {key[1]:,}" if key[0] == "random" else "default scene"


def order(rows):
    return sorted(rows, key=lambda k: (k[0] != "random", k[1]))


def main():
    stream = open(sys.argv[1]) if len(sys.argv) > 1 else sys.stdin
    context, rows = load(stream)
    if context:
        print(f"Run: {context.get('date', '?')} on {context.get('host_name', '?')}, "
              f"{context.get('num_cpus', '?')} CPUs at {context.get('mhz_per_cpu', '?')} MHz, "
              f"load average {context.get('load_avg', '?')}\n")

    print("### Median build time, heap vs locally-ordered (same run)\n")
    print("| input | N | heap wall ms | LO wall ms | LO/heap speed (wall) | heap CPU ms | LO CPU ms "
          "| LO/heap speed (CPU) | reps heap / LO | cv CPU heap / LO |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|---|---|")
    for key in order(rows):
        r = rows[key]
        h, l = r.get("heap"), r.get("lo")
        def cell(e, f, fmt="{:.1f}"):
            return fmt.format(e[f]) if e and f in e else "-"
        speed_w = f"{h['real'] / l['real']:.2f}x" if h and l else "-"
        speed_c = f"{h['cpu'] / l['cpu']:.2f}x" if h and l else "-"
        print(f"| {label(key)} | {size(rows, key):,} | {cell(h, 'real')} | {cell(l, 'real')} | {speed_w} "
              f"| {cell(h, 'cpu')} | {cell(l, 'cpu')} | {speed_c} "
              f"| {cell(h, 'reps', '{}')} / {cell(l, 'reps', '{}')} "
              f"| {cell(h, 'cv_cpu', '{:.1f}%')} / {cell(l, 'cv_cpu', '{:.1f}%')} |")

    print("\n### Growth exponent of build time in N (random triangles, least squares on log-log)\n")
    print("Leaf fill = N / 2^ceil(log2(N / 16)), the entries per leaf of the median-split k-d tree "
          "(leaf_size 16) at every (re)build.\n")
    print("Work = best-match queries x (nodes visited + distance evaluations) per query, from the "
          "counters; exponent(CPU time) ~= exponent(work) + exponent(CPU ns per unit of work).\n")
    print("| builder | size set | sizes | exponent, CPU time | exponent, wall time "
          "| exponent, work | exponent, CPU ns / work unit | local slopes (CPU) |")
    print("|---|---|---|---:|---:|---:|---:|---|")
    for builder in ("lo", "heap"):
        sizes_all = sorted(n for (k, n) in rows if k == "random" and builder in rows[(k, n)])
        sets = [("half-decades 1e4..1e6", [n for n in sizes_all if n in DECADES]),
                ("all measured", sizes_all)]
        families = {}
        for n in sizes_all:
            families.setdefault(round(leaf_fill(n), 2), []).append(n)
        for fill, ns in sorted(families.items()):
            if len(ns) >= 3:
                sets.append((f"equal leaf fill {fill}", ns))
        seen = set()
        for name, ns in sets:
            if len(ns) < 2 or tuple(ns) in seen:
                continue
            seen.add(tuple(ns))
            cpu = [(n, rows[("random", n)][builder]["cpu"]) for n in ns]
            real = [(n, rows[("random", n)][builder]["real"]) for n in ns]
            local = ", ".join(f"{math.log(t1 / t0) / math.log(n1 / n0):.3f}"
                              for (n0, t0), (n1, t1) in zip(cpu, cpu[1:]))
            shown = ", ".join(short(n) for n in ns)
            work = [(n, work_units(rows[("random", n)][builder], n)) for n in ns]
            unit = [(n, t / w) for (n, t), (_, w) in zip(cpu, work)]
            print(f"| {BUILDERS[builder]} | {name} | {shown} | **{fit(cpu)[0]:.3f}** "
                  f"| {fit(real)[0]:.3f} | {fit(work)[0]:.3f} | {fit(unit)[0]:.3f} | {local} |")

    print("\n### Work counters (exact, identical in every repetition)\n")
    print("| input | builder | leaf fill | queries / element | nodes visited / query "
          "| distance evals / query | heap pops / element | chain steps / element "
          "| build CPU us / query | build CPU ns / (node + eval) | elements / s (median, CPU time) |")
    print("|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    for key in order(rows):
        for builder in ("heap", "lo"):
            e = rows[key].get(builder)
            if not e:
                continue
            n = size(rows, key)
            queries = e["queries_per_elem"] * n
            us_per_query = e["cpu"] * 1e3 / queries
            ns_per_unit = us_per_query * 1e3 / (e["nodes_per_query"] + e["evals_per_query"])
            print(f"| {label(key)} | {BUILDERS[builder]} | {leaf_fill(n):.2f} "
                  f"| {e.get('queries_per_elem', 0):.3f} "
                  f"| {e.get('nodes_per_query', 0):.2f} | {e.get('evals_per_query', 0):.2f} "
                  f"| {e.get('heap_pops_per_elem', 0):.3f} | {e.get('chain_steps_per_elem', 0):.3f} "
                  f"| {us_per_query:.2f} | {ns_per_unit:.1f} | {e.get('items_per_second', 0):,.0f} |")


if __name__ == "__main__":
    main()
