#!/usr/bin/env python3
"""Turn compare.sh's raw records (runs.csv, heaps.csv) into results.csv and results.md.

Usage: tabulate.py OUTDIR        (plain python3)

results.csv columns:
  code,case,N,steps,threads,wall_s,particle_steps_per_s,peak_rss_mb,rss_per_particle_kb,
  speed_vs_liggghts
speed_vs_liggghts = particle_steps_per_s / LIGGGHTS' serial particle_steps_per_s on the same
scene in the same run (pour_pile rows only).
"""
import csv
import os
import sys


def f(x, fmt):
    try:
        return fmt % float(x)
    except (TypeError, ValueError):
        return "-"


def cpu_seconds(path):
    """user + system CPU seconds from a /usr/bin/time -v report (None when absent)."""
    try:
        t = open(path).read().splitlines()
    except OSError:
        return None
    v = [float(l.split(":")[-1]) for l in t if "User time" in l or "System time" in l]
    return sum(v) if v else None


def load(r):
    """'start→end' 1-minute load average of a run."""
    a, b = r.get("load_start") or "", r.get("load_end") or ""
    return "%s→%s" % (a, b) if a or b else "-"


def final_states(pp):
    """(code, threads, ke_trans, ke_rot, z_cm_mm, rebuilds) from each run's own thermo output."""
    rows = []
    for r in pp:
        d = r["dir"]
        try:
            if r["code"] == "liggghts":
                log = open(os.path.join(d, "log.liggghts")).read().splitlines()
                last = [l.split() for l in log if len(l.split()) == 8 and l.split()[0] == str(int(r["steps"]) + 1)]
                builds = [int(l.split()[-1]) for l in log if l.startswith("Neighbor list builds")]
                t = last[-1]
                rows.append((r["code"], r["threads"], float(t[3]), float(t[4]), float(t[5]) * 1e3,
                             str(sum(builds[2:4])) if len(builds) >= 4 else "-"))
            else:
                th = list(csv.DictReader(open(os.path.join(d, "thermo.csv"))))[-1]
                rows.append((r["code"] + ("" if r["case"] == "pour_pile" else " (%s)" % r["case"]), r["threads"], float(th["ke_trans"]), float(th["ke_rot"]),
                             float(th["z_cm"]) * 1e3, th.get("rebuilds", "-")))
        except (OSError, IndexError, KeyError, ValueError):
            continue
    return rows


def main():
    out = sys.argv[1]
    runs = list(csv.DictReader(open(os.path.join(out, "runs.csv"))))
    heaps_path = os.path.join(out, "heaps.csv")
    heaps = list(csv.DictReader(open(heaps_path))) if os.path.exists(heaps_path) else []
    for r in runs:
        r["cpu_s"] = cpu_seconds(os.path.join(r["dir"], "time.txt"))
        n, s, w, k = int(r["N"]), int(r["steps"]), float(r["wall_s"]), float(r["peak_rss_kb"])
        r["psps_cpu"] = n * s / r["cpu_s"] if r["cpu_s"] else float("nan")
        r["psps"] = n * s / w if w > 0 else float("nan")
        r["rss_mb"] = k / 1024.0
        r["rss_pp_kb"] = k / n
    lig = [r for r in runs if r["code"] == "liggghts" and r["case"] == "pour_pile" and r["threads"] == "1"]
    lig_psps = lig[0]["psps"] if lig else None
    lig_cpu = lig[0]["psps_cpu"] if lig else None
    lig2 = [r for r in runs if r["code"] == "liggghts" and r["case"] == "pour_pile" and r["threads"] == "2"]
    with open(os.path.join(out, "results.csv"), "w") as fo:
        fo.write("code,case,N,steps,threads,wall_s,particle_steps_per_s,peak_rss_mb,rss_per_particle_kb,speed_vs_liggghts,"
                 "cpu_s,particle_steps_per_cpu_s,cpu_speed_vs_liggghts\n")
        for r in runs:
            ratio = r["psps"] / lig_psps if (lig_psps and r["case"] not in ("pile", "baseline")) else ""
            cratio = r["psps_cpu"] / lig_cpu if (lig_cpu and r["case"] not in ("pile", "baseline")) else ""
            fo.write("%s,%s,%s,%s,%s,%s,%.0f,%.1f,%.3f,%s,%s,%.0f,%s\n" % (
                r["code"], r["case"], r["N"], r["steps"], r["threads"], r["wall_s"], r["psps"], r["rss_mb"],
                r["rss_pp_kb"], ("%.3f" % ratio) if ratio != "" else "",
                ("%.2f" % r["cpu_s"]) if r["cpu_s"] else "", r["psps_cpu"],
                ("%.3f" % cratio) if cratio != "" else ""))

    md = []
    mt = open(os.path.join(out, "machine.txt")).read().strip() if os.path.exists(os.path.join(out, "machine.txt")) else ""
    md.append("# repro vs LIGGGHTS: measured on this machine\n")
    md.append("```\n" + mt + "\n```\n")
    pp = [r for r in runs if r["case"] == "pour_pile" or r["case"].startswith("jitter")]
    if pp:
        md.append("## Same scene (pour_pile.in: settle in a cylinder, release at step RELEASE, heap)\n")
        md.append("| code | threads / ranks | N | steps | load (1-min avg, start→end) | wall s | particle-steps/s | vs LIGGGHTS serial | CPU s | particle-steps/CPU-s | vs LIGGGHTS (CPU) | peak RSS MB | RSS/particle kB |")
        md.append("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
        for r in pp:
            ratio = r["psps"] / lig_psps if lig_psps else float("nan")
            cr = r["psps_cpu"] / lig_cpu if lig_cpu else float("nan")
            md.append("| %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %.1f | %.2f |" % (
                r["code"] + ("" if r["case"] == "pour_pile" else " (%s)" % r["case"]), r["threads"], r["N"], r["steps"], load(r), r["wall_s"], f(r["psps"] / 1e6, "%.3f M"),
                f(ratio, "%.3f"), f(r["cpu_s"], "%.1f"), f(r["psps_cpu"] / 1e6, "%.3f M"), f(cr, "%.3f"), r["rss_mb"], r["rss_pp_kb"]))
        idp = os.path.join(out, "thread_identity.txt")
        if os.path.exists(idp):
            md.append("\nrepro final particles.csv, 1 vs 2 threads: **%s**\n" % open(idp).read().strip())
    fin = final_states(pp)
    if fin:
        md.append("## Final state (t = steps·dt)\n")
        md.append("| code | threads | KE trans J | KE rot J | z_cm mm | neighbour-list builds |")
        md.append("|---|---|---|---|---|---|")
        for row in fin:
            md.append("| %s | %s | %.3g | %.3g | %.4f | %s |" % row)
        md.append("")
    if heaps:
        md.append("## Final heaps (angle of repose, same reading for both codes)\n")
        md.append("| code | threads | reader | AOR deg | R² | fit window r mm | H mm | max top mm | x+ | x− | y+ | y− | dir. mean ± std |")
        md.append("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
        for h in heaps:
            md.append("| %s | %s | %s | %s | %s | %s–%s | %s | %s | %s | %s | %s | %s | %s ± %s |" % (
                h["code"], h["threads"], h["reader"], h["aor_deg"], h["r2"], h["fit_from_mm"], h["fit_to_mm"],
                h["heap_H_mm"], h["max_top_mm"], h["x+"] or "-", h["x-"] or "-", h["y+"] or "-", h["y-"] or "-",
                h["dir_mean"], h["dir_std"]))
        md.append("\n(aor_from_dump.py's spread columns are its 4 quadrants [−π,−π/2)…; repro::measure's are the wedges "
                  "centred on x+, x−, y+, y−.)\n")
    pile = [r for r in runs if r["case"] == "pile"]
    base = [r for r in runs if r["case"] == "baseline"]
    base_kb = float(base[0]["peak_rss_kb"]) if base else None
    if base_kb is not None:
        md.append("Empty-process baseline (the same binary on a 10-particle pile): peak RSS %.1f MB.\n" % (base_kb / 1024))
    if pile:
        md.append("## repro scaling: settling pile, N → 4N\n")
        md.append("| N | threads | steps | load (start→end) | wall s | particle-steps/s | ratio to the previous N | CPU s | particle-steps/CPU-s | ratio to the previous N (CPU) | peak RSS MB | (RSS − baseline)/N bytes |")
        md.append("|---|---|---|---|---|---|---|---|---|---|---|---|")
        prev = {}
        for r in sorted(pile, key=lambda r: (int(r["threads"]), int(r["N"]))):
            t = r["threads"]
            ratio = r["psps"] / prev[t]["psps"] if t in prev else None
            cratio = r["psps_cpu"] / prev[t]["psps_cpu"] if t in prev else None
            md.append("| %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %.1f | %s |" % (
                r["N"], t, r["steps"], load(r), r["wall_s"], f(r["psps"] / 1e6, "%.3f M"),
                ("%.3f (N ×%.2f)" % (ratio, int(r["N"]) / int(prev[t]["N"]))) if ratio else "-",
                f(r["cpu_s"], "%.1f"), f(r["psps_cpu"] / 1e6, "%.3f M"), f(cratio, "%.3f") if cratio else "-",
                r["rss_mb"], ("%.0f" % ((float(r["peak_rss_kb"]) - base_kb) * 1024 / int(r["N"]))) if base_kb is not None else "-"))
            prev[t] = r
        one = sorted([r for r in pile if r["threads"] == "1"], key=lambda r: int(r["N"]))
        if len(one) >= 2:
            a, b = one[0], one[-1]
            marg = (float(b["peak_rss_kb"]) - float(a["peak_rss_kb"])) / (int(b["N"]) - int(a["N"]))
            md.append("\nMarginal memory (peak RSS difference between N=%s and N=%s, 1 thread): **%.3f kB/particle** (%.0f bytes)\n"
                      % (a["N"], b["N"], marg, marg * 1024))
        big = {r["threads"]: r for r in pile if int(r["N"]) == max(int(x["N"]) for x in pile)}
        if "1" in big and "2" in big:
            md.append("Threads at N=%s: 2-thread wall / 1-thread wall = %.3f (speed-up %.2f)\n" % (
                big["1"]["N"], float(big["2"]["wall_s"]) / float(big["1"]["wall_s"]),
                float(big["1"]["wall_s"]) / float(big["2"]["wall_s"])))
    ppt = {r["threads"]: r for r in pp if r["code"] == "repro" and r["case"] == "pour_pile"}
    if "1" in ppt and "2" in ppt:
        md.append("Threads on the pour_pile scene: speed-up %.2f with 2 threads\n" % (
            float(ppt["1"]["wall_s"]) / float(ppt["2"]["wall_s"])))
    # instruction counts
    cgp = os.path.join(out, "callgrind", "instructions.csv")
    cg = {}
    if os.path.exists(cgp):
        for r in csv.DictReader(open(cgp)):
            try:
                cg.setdefault(r["code"], {})[int(r["steps"])] = (int(r["N"]), int(r["instructions"]))
            except (ValueError, TypeError):
                pass
    ips = {}
    for code, d in cg.items():
        if len(d) >= 2:
            (s1, (n1, i1)), (s2, (n2, i2)) = sorted(d.items())[0], sorted(d.items())[-1]
            ips[code] = (i2 - i1) / (n1 * (s2 - s1))
    if ips:
        md.append("## Instruction counts (valgrind callgrind, serial, same scene in the cylinder)\n")
        md.append("| code | steps runs | instructions | instructions per particle-step (difference of the two runs) |")
        md.append("|---|---|---|---|")
        for code, d in sorted(cg.items()):
            md.append("| %s | %s | %s | %s |" % (code, ", ".join(str(k) for k in sorted(d)),
                                                ", ".join("%.4g" % v[1] for _, v in sorted(d.items())),
                                                f(ips.get(code), "%.0f")))
        if "repro" in ips and "liggghts" in ips:
            md.append("\nLIGGGHTS / repro instructions per particle-step: **%.2f**\n" % (ips["liggghts"] / ips["repro"]))
    # headline
    rp = {r["threads"]: r for r in pp if r["code"] == "repro" and r["case"] == "pour_pile"}
    lines = []
    if lig and "1" in rp:
        lines.append("| repro 1 thread / LIGGGHTS 1 rank (wall) | **%.2f** | %s / %s |" % (rp["1"]["psps"] / lig_psps, load(rp["1"]), load(lig[0])))
        lines.append("| repro 1 thread / LIGGGHTS 1 rank (CPU time) | **%.2f** | |" % (rp["1"]["psps_cpu"] / lig_cpu))
    if lig2 and "2" in rp:
        lines.append("| repro 2 threads / LIGGGHTS 2 ranks (wall) | **%.2f** | %s / %s |" % (rp["2"]["psps"] / lig2[0]["psps"], load(rp["2"]), load(lig2[0])))
    tp = os.path.join(out, "liggghts_timeouts.txt")
    if not lig2 and os.path.exists(tp) and "2" in rp:
        for line in open(tp).read().split("\n"):
            parts = line.split()
            if len(parts) == 2 and parts[0] == "2" and float(parts[1]) > 0:
                bound = int(rp["2"]["N"]) * int(rp["2"]["steps"]) / float(parts[1])
                lines.append("| repro 2 threads / LIGGGHTS 2 ranks (wall) | **> %.2f** (LIGGGHTS cut after %s s: < %.3g particle-steps/s) | %s |"
                             % (rp["2"]["psps"] / bound, parts[1], bound, load(rp["2"])))
    if lig and "2" in rp:
        lines.append("| repro 2 threads / LIGGGHTS 1 rank (wall) | %.2f | |" % (rp["2"]["psps"] / lig_psps))
    if lig and lig2:
        lines.append("| LIGGGHTS 1 → 2 ranks speed-up (wall) | %.2f | |" % (lig2[0]["psps"] / lig_psps))
    if "1" in rp and "2" in rp:
        lines.append("| repro 1 → 2 threads speed-up (wall), pour pile | %.2f | |" % (float(rp["1"]["wall_s"]) / float(rp["2"]["wall_s"])))
    if ips.get("repro") and ips.get("liggghts"):
        lines.append("| LIGGGHTS / repro instructions per particle-step | %.2f | callgrind |" % (ips["liggghts"] / ips["repro"]))
    if pile:
        one = sorted([r for r in pile if r["threads"] == "1"], key=lambda r: int(r["N"]))
        if len(one) >= 2:
            a, b = one[0], one[-1]
            lines.append("| cost per particle-step N=%s / N=%s (CPU time, 1 thread) | %.2f | |" % (b["N"], a["N"], a["psps_cpu"] / b["psps_cpu"]))
            if base_kb is not None:
                lines.append("| (peak RSS − baseline) / N at N=%s | %.0f bytes | |" % (b["N"], (float(b["peak_rss_kb"]) - base_kb) * 1024 / int(b["N"])))
        big = {r["threads"]: r for r in pile if int(r["N"]) == max(int(x["N"]) for x in pile)}
        if "1" in big and "2" in big:
            lines.append("| repro 1 → 2 threads speed-up (wall), pile N=%s | %.2f | %s / %s |" % (
                big["1"]["N"], float(big["1"]["wall_s"]) / float(big["2"]["wall_s"]), load(big["1"]), load(big["2"])))
    if lines:
        md.append("## Headline ratios (each from runs of this invocation)\n")
        md.append("| ratio | value | load (start→end) |")
        md.append("|---|---|---|")
        md.extend(lines)
        md.append("")
    md.append("particle-steps/CPU-s = N·steps / (user + system CPU time): for a 1-thread run, what the wall rate "
              "would be on an idle core, the load-robust figure on a shared machine (for 2 threads it measures work, "
              "not speed).\n")
    md.append("particle-steps/s = N·steps / wall time of the whole process (/usr/bin/time -v), start-up, input "
              "and output included; peak RSS from the same. Other jobs share the 2 cores: see the load averages above.\n")
    open(os.path.join(out, "results.md"), "w").write("\n".join(md) + "\n")


if __name__ == "__main__":
    main()
