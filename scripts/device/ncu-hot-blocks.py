#!/usr/bin/env python3
"""The hottest straight-line blocks of one kernel, from an Nsight Compute source page.

Reads the CSV that `ncu --import R --page source --csv --print-source sass` writes (gpu-profile.sh keeps it as
ncu-NAME-source.csv) and groups consecutive SASS instructions with the same execution count into blocks, then prints
the blocks that executed the most warp instructions: their share of the kernel's instructions and of its stall
samples, length, execution count, mean active threads, and (with --list) their instructions. A frame bound by
instruction issue spends its time where these shares are.

Usage: ncu-hot-blocks.py SOURCE.csv [--top N] [--list]
"""
import argparse
import csv


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("csv")
    ap.add_argument("--top", type=int, default=25)
    ap.add_argument("--list", action="store_true", help="print each block's instructions")
    a = ap.parse_args()
    with open(a.csv, newline="") as f:
        rows = list(csv.reader(f))
    head = next(i for i, r in enumerate(rows) if "Address" in r and "Source" in r)
    h = rows[head]
    col = {name: h.index(name) for name in ("Address", "Source", "Instructions Executed",
                                            "Warp Stall Sampling (All Samples)", "Avg. Threads Executed")}
    ins = []
    for r in rows[head + 1:]:
        try:
            ins.append((r[col["Address"]], r[col["Source"]].strip(), int(r[col["Instructions Executed"]]),
                        int(r[col["Warp Stall Sampling (All Samples)"]]), float(r[col["Avg. Threads Executed"]])))
        except (ValueError, IndexError):
            continue  # a line without counts (a label, a header repeated)
    total = sum(x[2] for x in ins) or 1
    samples = sum(x[3] for x in ins) or 1
    blocks, cur = [], []
    for x in ins:
        if cur and x[2] != cur[-1][2]:
            blocks.append(cur)
            cur = []
        cur.append(x)
    if cur:
        blocks.append(cur)
    print(f"instructions {len(ins)} executed {total} samples {samples}")
    blocks.sort(key=lambda b: -sum(x[2] for x in b))
    for b in blocks[:a.top]:
        e, s = sum(x[2] for x in b), sum(x[3] for x in b)
        print(f"{100 * e / total:5.1f}% instr {100 * s / samples:5.1f}% samples n={len(b):3d} count={b[0][2]} "
              f"thr={b[0][4]:.1f} at {b[0][0]}")
        if a.list:
            for x in b:
                print("      ", x[1])


if __name__ == "__main__":
    main()
