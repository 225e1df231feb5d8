#!/usr/bin/python3
"""Exports a Troupe-Synth sequence (3 dancers, 5 s, with its music) as a user would, with
`troupe export --to all` and an FBX with Mixamo names, then lets Blender open every file
(check_in_blender.py) in one launch.

    blender_test.py --troupe BIN --work DIR

Exits 77 (ctest's SKIP_RETURN_CODE) when Blender is not installed.
"""
import argparse
import os
import shutil
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
TROUPE_BLENDER_DIR = os.path.join(HERE, "..", "..", "src", "export", "blender")


def run(*command, cwd=None):
    result = subprocess.run(command, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, cwd=cwd)
    if result.returncode != 0:
        sys.exit("blender_test: %s failed (%d):\n%s" % (" ".join(command), result.returncode, result.stdout[-4000:]))
    return result.stdout


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--troupe", required=True)
    parser.add_argument("--work", required=True)
    args = parser.parse_args()
    args.work = os.path.abspath(args.work)
    blender = shutil.which("blender")
    if not blender:
        print("no blender on PATH (Debian: apt-get install blender); skipped")
        sys.exit(77)
    shutil.rmtree(args.work, ignore_errors=True)
    dataset, out = os.path.join(args.work, "synth"), os.path.join(args.work, "export")
    troupe = [os.path.abspath(args.troupe), "--quiet", "--threads", "1"]
    run(*troupe, "synth", "--out", dataset, "--sequences", "1", "--dancers", "3", "--seconds", "5",
        "--sample-rate", "8000")
    [sequence] = os.listdir(os.path.join(dataset, "motions_smpl"))
    name = sequence[:-len(".pkl")]
    music = os.path.join(dataset, "musics", name + ".wav")
    # Relative paths, as a user types them (Blender itself only takes absolute ones).
    motion = os.path.join("synth", "motions_smpl", sequence)
    run(*troupe, "export", motion, "--to", "all", "--audio", os.path.relpath(music, args.work), "--out", "export",
        cwd=args.work)
    run(*troupe, "export", motion, "--to", "fbx", "--names", "mixamo", "--out", "mixamo", cwd=args.work)
    report = run(blender, "-b", os.path.join(out, name + ".blend"), "--factory-startup", "--python-exit-code", "1",
                 "--python", os.path.join(HERE, "check_in_blender.py"), "--", out, name,
                 os.path.join(args.work, "mixamo", name + ".fbx"), music, TROUPE_BLENDER_DIR)
    print("\n".join(line for line in report.splitlines() if "within" in line or "check_in_blender" in line))
    shutil.rmtree(args.work, ignore_errors=True)


main()
