#!/usr/bin/python3
"""Scores detection runs for the bench sections and prints the Markdown table.

Shared by the detection sections (31_detection_itk.sh; 30_detection.sh has the
same scoring inline and can call this instead). Input: a rows CSV with
columns phantom,tool,downsample,wall_s,rss_mb,json,beads_csv, one per run,
where json is the `tomodem compare truth.csv beads.csv --json X.cmp.json
--pairs X.pairs.csv` output (the pairs file next to it) and the truth is
WORK/phantoms/<phantom>/truth.csv. Per run: detected / truth, false beads
(detected with no truth partner), median and RMS centre error and radius bias
and RMS radius error over the matched pairs.

`time vs peer` (< 1: TomoDEM faster): on a `tomodem` row, its wall time over
the fastest peer run of the same phantom and downsample; with
--ratio-on-peer-rows, also on each peer row, TomoDEM's wall time over that
row's. Optional --labels TOOL=TEXT renames tools in the table, --png writes
a time-against-centre-error plot (needs matplotlib).

usage: score_detection.py ROWS.csv WORK --peer TOOL [--peer TOOL ...]
       [--ratio-on-peer-rows] [--labels TOOL=TEXT ...] [--png OUT.png --png-ref images/x.png]
"""
import argparse
import csv
import json
import math
import statistics
import sys


def score(rows_csv, work):
    out = []
    for r in csv.DictReader(open(rows_csv)):
        c = json.load(open(r["json"]))
        truth_n = c["matched"] + c["unmatched_reference"]
        pairs = list(csv.DictReader(open(r["json"].replace(".cmp.json", ".pairs.csv"))))
        tr = {p["id"]: float(p["r_um"]) for p in csv.DictReader(open(f"{work}/phantoms/{r['phantom']}/truth.csv"))}
        ot = {p["id"]: float(p["r_um"]) for p in csv.DictReader(open(r["beads_csv"]))}
        d = [float(p["displacement_um"]) for p in pairs]
        dr = [ot[p["id_other"]] - tr[p["id_ref"]] for p in pairs]
        out.append(dict(r, truth=truth_n, matched=c["matched"], false=c["unmatched_other"],
                        rate=c["matched"] / truth_n if truth_n else math.nan,
                        med=statistics.median(d) if d else math.nan,
                        rms=math.sqrt(sum(x * x for x in d) / len(d)) if d else math.nan,
                        rbias=statistics.mean(dr) if dr else math.nan,
                        rrms=math.sqrt(sum(x * x for x in dr) / len(dr)) if dr else math.nan))
    return out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("rows")
    ap.add_argument("work")
    ap.add_argument("--peer", action="append", required=True, help="tool name of a peer run (repeatable)")
    ap.add_argument("--ratio-on-peer-rows", action="store_true")
    ap.add_argument("--labels", nargs="*", default=[], help="TOOL=TEXT: display name of a tool")
    ap.add_argument("--png")
    ap.add_argument("--png-ref", help="path of the PNG as the Markdown refers to it")
    ap.add_argument("--title", default="Detection: time against error")
    a = ap.parse_args()
    label = dict(x.split("=", 1) for x in a.labels)
    out = score(a.rows, a.work)
    wall = {(o["phantom"], o["tool"], o["downsample"]): float(o["wall_s"]) for o in out}
    print("| phantom | tool | downsample | wall (s) | peak RSS (MB) | detected / truth | false beads | "
          "median centre err (µm) | RMS centre err (µm) | radius bias (µm) | RMS radius err (µm) | time vs peer |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for o in out:
        key = (o["phantom"], o["downsample"])
        ratio = ""
        if o["tool"] == "tomodem":
            peers = [wall[(key[0], p, key[1])] for p in a.peer if (key[0], p, key[1]) in wall]
            if peers and min(peers) > 0:
                ratio = f"{float(o['wall_s']) / min(peers):.2f}"
        elif a.ratio_on_peer_rows and o["tool"] in a.peer:
            ref = wall.get((key[0], "tomodem", key[1]))
            if ref is not None and float(o["wall_s"]) > 0:
                ratio = f"{ref / float(o['wall_s']):.2f}"
        print(f"| {o['phantom']} | {label.get(o['tool'], o['tool'])} | {o['downsample']} | {float(o['wall_s']):.1f} | "
              f"{o['rss_mb']} | {o['matched']} / {o['truth']} ({100 * o['rate']:.1f} %) | {o['false']} | "
              f"{o['med']:.2f} | {o['rms']:.2f} | {o['rbias']:+.2f} | {o['rrms']:.2f} | {ratio} |")
    if a.png:
        try:
            import matplotlib
            matplotlib.use("Agg")
            import matplotlib.pyplot as plt
        except ImportError:
            print()
            print("(matplotlib missing: no plot)")
            return
        fig, ax = plt.subplots(figsize=(6, 4))
        tools = list(dict.fromkeys(o["tool"] for o in out))
        for tool, m in zip(tools, "osD^v<>"):
            pts = [o for o in out if o["tool"] == tool]
            ax.scatter([float(o["wall_s"]) for o in pts], [o["rms"] for o in pts], marker=m,
                       label=label.get(tool, tool))
            for o in pts:
                ax.annotate(f"{o['phantom']} /{o['downsample']}", (float(o["wall_s"]), o["rms"]), fontsize=7)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("wall time (s)")
        ax.set_ylabel("RMS centre error (µm)")
        ax.legend()
        ax.set_title(a.title)
        fig.tight_layout()
        fig.savefig(a.png, dpi=100)
        print()
        print(f"![time against centre error]({a.png_ref or a.png})")


if __name__ == "__main__":
    sys.exit(main())
