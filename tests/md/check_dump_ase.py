"""md run --dump read by ASE: every frame of dump.xyz parses with ase.io.read(..., index=':')
(extended XYZ), with the cell, periodicity, columns and comment keys md writes; and md
snapshot --cycle's animated GIF holds one image per frame of the cycle (read with PIL).

usage: /usr/bin/python3 check_dump_ase.py PATH_TO_MD SCRATCH_DIR   (exit 77: ase missing)
"""
import math
import os
import shutil
import subprocess
import sys

try:
    import ase.io
except ImportError:
    print("check_dump_ase: ase is not installed (python3-ase): skipped")
    sys.exit(77)

md, scratch = sys.argv[1], sys.argv[2]
shutil.rmtree(scratch, ignore_errors=True)
os.makedirs(scratch)
run = os.path.join(scratch, "run")
K, E = 6, 3
subprocess.run([md, "run", "--set", "relax_steps=20000", "--set", "transient_cycles=5",
                "--set", "measure_cycles=10", "--set", "checkpoint_seconds=0", "--set", "runs=1",
                "--set", "N=30", "--dump", str(E), "--set", "dump_phases=%d" % K, "-o", run,
                "--quiet"], check=True)
failed = []


def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what)
    if not ok:
        failed.append(what)


frames = ase.io.read(os.path.join(run, "dump.xyz"), index=":")
# the window: cycles 5 .. 15 (P = 4000 steps); dumped cycles 5, 8, 11 (14 ends at 14 + 5/6
# periods, step 59333 <= 60000, so 14 too): 4 cycles of K frames
check(len(frames) == 4 * K, "ASE reads %d frames (expected %d)" % (len(frames), 4 * K))
r_max = 0.1 + 2 * 0.02
ok_cell = ok_cols = ok_info = ok_pos = True
for j, a in enumerate(frames):
    ok_cell &= list(a.pbc) == [True, False, False] and \
        all(abs(x - y) < 1e-9 for x, y in zip(a.cell.lengths(), [1.0, 1e4, 2 * r_max]))
    ok_cols &= len(a) == 30 and all(k in a.arrays for k in ("id", "radius", "velo", "class")) \
        and a.arrays["velo"].shape == (30, 3) and list(a.arrays["id"]) == list(range(30)) \
        and a.get_chemical_symbols() == ["X"] * 30
    info = a.info
    ok_info &= info.get("frame") == j and info.get("frames") == len(frames) and \
        info.get("bin") == j % K and info.get("cycle") == 5 + E * (j // K) and \
        info.get("run") == 0 and "seed" in info and "time" in info and \
        abs(info["plate_y"] - 0.05 * math.sin(2 * math.pi * info["phase"])) < 1e-9 and \
        abs(info["phase_nominal"] - (j % K) / K) < 1e-12 and \
        abs(list(info["Origin"])[1] - info["plate_y"]) < 1e-9
    pos = a.get_positions()
    ok_pos &= bool((pos[:, 2] == 0).all() and (pos[:, 0] >= 0).all() and (pos[:, 0] < 1).all()
                   and (a.arrays["velo"][:, 2] == 0).all())
check(ok_cell, "every frame: pbc T F F, cell W x top_gap x 2 r_max")
check(ok_cols, "every frame: 30 particles, columns id, radius, velo (3), class, species X")
check(ok_info, "every frame: frame, frames, cycle, bin, run, seed, time, plate_y = A sin(2 pi "
      "phase), Origin at the plate")
check(ok_pos, "every frame: z = 0, x in [0, W), vz = 0")
check("params" in frames[0].info and "dump_every=3" in frames[0].info["params"],
      "the first frame carries the parameters")

gif = os.path.join(scratch, "cycle.gif")
subprocess.run([md, "snapshot", os.path.join(run, "dump.xyz"), "--cycle", "--frame", str(K + 1),
                "-o", gif], check=True)
try:
    from PIL import Image
    im = Image.open(gif)
    check(im.n_frames == K and im.info.get("loop") == 0,
          "the cycle's GIF: %d images (expected %d), looping" % (im.n_frames, K))
except ImportError:
    print("PIL missing: the GIF's frames not counted")

sys.exit(1 if failed else 0)
