#!/usr/bin/env python3
"""Writes the fuzz-cli seed corpus (tests/fuzz/corpus/fuzz-cli/): realistic command
lines of every program, from the README and each --help. A seed is byte 0 = the
program's index in kCliPrograms (tests/fuzz/cli_oracle.h), then the arguments joined
by NUL bytes. Run from anywhere; rewrites the folder's seeds."""
import pathlib

PROGRAMS = ["tarsus-terrain", "tarsus-ik-bench", "tarsus-bench", "tarsus-demo", "tarsus-sim"]
SEEDS = {
    "tarsus-terrain": [
        "--help",
        "info --help",
        "generate --help",
        "info my-mesh.obj --up z --scale 2",
        "info assets/terrains/step.obj",
        "generate playground --seed 3 --size 64 --out playground.ply",
        "generate flat --cells 0 --out t.obj",
        "generate hills --size nan --out t.obj",
        "generate stairs --seed 18446744073709551615 --size 100000 --cells 4096 --out s.obj",
        "info step.obj --scale nan",
        "",
    ],
    "tarsus-ik-bench": [
        "--help",
        "--json ik.json",
        "--quick --seed 7 --filter chain3",
        "--bogus",
        "--seed -1",
    ],
    "tarsus-bench": [
        "--help",
        "--creatures 100,10000 --threads 1,2 --lod off,on --species spider",
        "--quick",
        "--json r.json --csv r.csv --plot plots/",
        "--quick --creatures 10,100 --threads 1,2 --json bench.json --csv bench.csv",
        "--seconds nan --creatures 1 --threads 1 --lod off",
        "--ik fabrik,fabrik-unconstrained,two-bone --trajectories on,off --budget 0",
        "--species mixed --seconds 600 --budget 3600 --seed 9 --assets assets",
        "--lod maybe",
        "--spawn spider:600 --spawn ant:400 --threads 2 --lod on",
        "--creatures 100,1000 --spawn spider --spawn crab",
        "--spawn spider:10 --spawn ant",
    ],
    "tarsus-demo": [
        "--help",
        "--scene assets/scenes/stairs.json",
        "--terrain my-mesh.ply --up z --scale 0.01",
        "--spawn spider:10 --spawn centipede:2 --select 0 --panel gait",
        "--frames 240 --screenshot shot.png",
        "--frames 90 --width 960 --height 540 --spawn spider:3 --select 0 --panel gait --screenshot s.png",
        "--spawn :3",
        "--width 10 --threads 2 --seed 5",
        "--terrain assets/terrains/stairs-8m.obj --keep-obstacles --spawn ant",
        "--layout l.ini --reset-layout --dump-ui ui.json --panel inspector",
        "--keep-obstacles",
    ],
    "tarsus-sim": [
        "--help",
        "--spawn spider:20 --seconds 30 --threads 2 --json report.json",
        "--terrain assets/terrains/stairs-8m.obj --spawn ant",
        "--dt nan",
        "--scene assets/scenes/playground.json --seed 3",
        "--spawn spider --count 20 --gltf walk.glb --gltf-terrain --gltf-tolerance-mm 0.5",
        "--rig spider.glb --rig-map spider.map.json --gltf walk.gltf --gltf-fps 30",
        "--gltf-terrain --rig-map m.json",
        "--terrain assets/terrains/stairs-8m.obj",
        "--terrain t.ply --keep-obstacles --spawn ant:2 --spawn my/c.json --count 4",
        "--creature spider --count 20",
        "--spawn ant:0",
    ],
}


def main() -> None:
    out = pathlib.Path(__file__).resolve().parent.parent / "corpus" / "fuzz-cli"
    out.mkdir(parents=True, exist_ok=True)
    for old in out.iterdir():
        old.unlink()
    import sys
    programs = sys.argv[1:] or PROGRAMS
    for name in programs:
        index = PROGRAMS.index(name)
        short = name.removeprefix("tarsus-")
        for n, line in enumerate(SEEDS[name]):
            args = line.split(" ") if line else []
            data = bytes([index]) + b"\0".join(a.encode() for a in args)
            (out / f"{short}-{n:02d}").write_bytes(data)


if __name__ == "__main__":
    main()
