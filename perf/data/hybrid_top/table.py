#!/usr/bin/env python3
"""The tables of perf/RESULTS.md, section 0n, from measure.sh's output: python3 table.py OUT.jsonl"""
import json
import math
import sys

runs = {}
for line in open(sys.argv[1]):
    args, _, text = line.rstrip("\n").partition("\t")
    runs[args] = json.loads(text)
scenes = []
for args in runs:
    scene = args.split(" ")[0]
    if scene not in scenes:
        scenes.append(scene)
sizes = (8, 32, 128, 512, 2048)


def cost(args):
    return runs[args]["sah_cost"]


print("| scene | tree | clusters | SAH cost | / greedy | / binned SAH | then 8 rounds | / greedy + 8 | "
      "/ binned SAH + 8 |")
print("|---|---|---:|---:|---:|---:|---:|---:|---:|")
for scene in scenes:
    greedy, binned = cost(scene), cost(f"{scene} --builder binned-sah")
    greedy_pass, binned_pass = cost(f"{scene} --optimize 8"), cost(f"{scene} --builder binned-sah --optimize 8")
    name = scene.split("/")[-1].split(":")[-1]
    print(f"| {name} | greedy | | {greedy:.3f} | 1 | {greedy / binned:.4f} | {greedy_pass:.3f} | 1 | "
          f"{greedy_pass / binned_pass:.4f} |")
    print(f"| {name} | binned SAH | | {binned:.3f} | {binned / greedy:.4f} | 1 | {binned_pass:.3f} | "
          f"{binned_pass / greedy_pass:.4f} | 1 |")
    for s in sizes:
        h, hp = runs[f"{scene} --hybrid {s}"], cost(f"{scene} --hybrid {s} --optimize 8")
        c = h["sah_cost"]
        print(f"| {name} | hybrid S={s} | {h['hybrid_clusters']} | {c:.3f} | {c / greedy:.4f} | {c / binned:.4f} | "
              f"{hp:.3f} | {hp / greedy_pass:.4f} | {hp / binned_pass:.4f} |")

print()
print("| top, weight | " + " | ".join(f"S={s}" for s in sizes) + " | all |")
print("|---|" + "---:|" * (len(sizes) + 1))
for label, suffix in [("sweep, unit (default)", ""), ("sweep, cost", " --hybrid-weight cost"),
                      ("sweep, elements", " --hybrid-weight elements"), ("binned, unit", " --hybrid-binned"),
                      ("binned, cost", " --hybrid-binned --hybrid-weight cost"),
                      ("binned, elements", " --hybrid-binned --hybrid-weight elements")]:
    cells, every = [], []
    for s in sizes:
        ratios = [cost(f"{scene} --hybrid {s}{suffix}") / cost(scene) for scene in scenes]
        every += ratios
        cells.append(f"{math.exp(sum(map(math.log, ratios)) / len(ratios)):.4f}")
    print(f"| {label} | " + " | ".join(cells) + f" | {math.exp(sum(map(math.log, every)) / len(every)):.4f} |")
