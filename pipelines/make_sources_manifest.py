"""Regenerate hmimic/data/sources.json (origins + sha256 of the default data set).

Run from the repository root with the shared data beside it:
    .venv/bin/python pipelines/make_sources_manifest.py ../shared/data
Only checksums and public origins are recorded; the data files themselves are never committed.
"""

from __future__ import annotations

import hashlib
import json
import sys
from pathlib import Path

RAW = "https://raw.githubusercontent.com/{repo}/{commit}/{path}"
CMU = "CMU Graphics Lab Motion Capture Database, free for all uses (mocap.cs.cmu.edu)"
JSK = "CC BY-SA 4.0 (JAXON_JVRC license.txt)"
CHOREONOID = ("start-jsk/rtmros_choreonoid", "17b6edf358dc5fcef3ae7132074035ee3368f443")

ORIGINS: dict[str, tuple[str, str, str, str]] = {
    "mocap/cmu_02_01_walk.bvh": ("BartMoyaers/BvhToDeepMimic",
                                 "aec0ad5214021ccff7bbafec5c4aa53c30c2e279", "InputBvh/02_01.bvh",
                                 CMU),
    "mocap/cmu_131_01_start_walk_stop.bvh": ("yuki-koyama/bvh11",
                                             "c9072174fe89e0bf9776a092179b464ea39975e5",
                                             "resources/131_01.bvh", CMU),
    "mocap/sfu_0005_Walking001.bvh": ("BartMoyaers/BvhToDeepMimic",
                                      "02049a52b72e504e72f0e053506b1e7506582003",
                                      "bvhtodeepmimic/tests/0005_Walking001.bvh",
                                      "SFU Motion Capture Database (acknowledge mocap.cs.sfu.ca)"),
    "mocap/mass_run.bvh": ("lsw9021/MASS", "e44c2ef184cb55d45afd16b000414c84092ae18e",
                           "data/motion/run.bvh", "Apache-2.0 (MASS repository)"),
    "mocap/cmu_16_36_run_daz.bvh": ("jaanga/cookbook", "87b8826d2367248bd7a88d083d5531017a216e97",
                                    "bvh-reader/bvh-cmu-daz/16_36.bvh", CMU),
    "mocap/cmu_136_10_crouch_walk.bvh": ("una-dinosauria/cmu-mocap",
                                         "5d98bb6b62b4735d89ff5f53e96899de2b92d8b4",
                                         "data/136/136_10.bvh", CMU),
    "robots/JAXON_JVRC/JAXON_JVRC.urdf": ("start-jsk/rtmros_choreonoid",
                                          "ba2f63c9c4c17ffb4f210b32dcefe1a12619819e",
                                          "hrpsys_ros_bridge_jvrc/models/JAXON_JVRC.urdf", JSK),
}
# The crouch-walk clip is an excerpt of its source take: every 4th row from the row starting
# "15.6347 ", 42 rows, at 30 fps, under the source's own header.
DERIVED = {"mocap/cmu_136_10_crouch_walk.bvh": {
    "kind": "bvh_excerpt", "first_row_prefix": "15.6347 ", "step": 4, "count": 42,
    "frame_time": ".0333333"}}
# Running and sneak excerpts of takes in the same CMU mirror (SOURCES.md rows): source path,
# then the derive recipe: first row prefix, step, count, Frame Time as the excerpt file has it.
# The mirror uses CRLF on most lines and the excerpts LF; derive_excerpt normalises first.
CMU_MIRROR = ("una-dinosauria/cmu-mocap", "5d98bb6b62b4735d89ff5f53e96899de2b92d8b4")
CMU_EXCERPTS = {
    "cmu_09_03_run": ("009/09_03", "0.5552 17.1131 -23.0715 1.2002", 2, 64, ".0166666"),
    "cmu_09_07_run": ("009/09_07", "1.9282 18.4484 -23.8615 -4.5341", 2, 69, ".0166666"),
    "cmu_16_35_run": ("016/16_35", "0.9489 18.0131 -32.5725 -4.0537", 2, 81, ".0166666"),
    "cmu_16_46_run": ("016/16_46", "0.9914 16.7391 -36.7625 6.5318", 2, 68, ".0166666"),
    "cmu_35_18_run": ("035/35_18", "-0.2832 16.7024 -30.2583 -5.0205", 2, 88, ".0166666"),
    "cmu_35_24_run": ("035/35_24", "-1.6954 17.1022 -30.0874 -3.8874", 2, 75, ".0166666"),
    "cmu_35_26_run": ("035/35_26", "-0.6473 17.2478 -27.8020 2.1573", 2, 69, ".0166666"),
    "cmu_127_05_run": ("127/127_05", "0.1041 16.5517 -36.2110 8.8206", 2, 23, ".0166666"),
    "cmu_143_41_crouch_walk": ("143/143_41", "-22.3059 14.5681 2.3514 -178.2030", 4, 93,
                               ".0333333"),
}
# The two brisk walks (issue 39) are excerpts of the same mirror's earlier cgspeed folder layout
# (SOURCES.md: the later commit's data/ tree has no separate copy of either take).
CMU_MIRROR_MB2 = ("una-dinosauria/cmu-mocap", "1eb6cbdd0db2ae3f8ae76c8f39c9282b90ebe635")
CMU_MB2_EXCERPTS = {
    "cmu_07_12_fast_walk": ("cmuconvert-mb2-01-09/07/07_12", "8.0779 15.9521 -37.7837 -2.5470",
                            2, 129, ".0166666"),
    "cmu_105_17_fast_walk": ("cmuconvert-mb2-102-111/105/105_17",
                             "8.4193 15.2743 20.9114 -181.2390", 2, 100, ".0166666"),
}
for _name, (_src, _prefix, _step, _count, _time) in CMU_EXCERPTS.items():
    ORIGINS[f"mocap/{_name}.bvh"] = (*CMU_MIRROR, f"data/{_src}.bvh", CMU)
    DERIVED[f"mocap/{_name}.bvh"] = {"kind": "bvh_excerpt", "first_row_prefix": _prefix,
                                     "step": _step, "count": _count, "frame_time": _time}
for _name, (_src, _prefix, _step, _count, _time) in CMU_MB2_EXCERPTS.items():
    ORIGINS[f"mocap/{_name}.bvh"] = (*CMU_MIRROR_MB2, f"{_src}.bvh", CMU)
    DERIVED[f"mocap/{_name}.bvh"] = {"kind": "bvh_excerpt", "first_row_prefix": _prefix,
                                     "step": _step, "count": _count, "frame_time": _time}


def main(root: Path) -> None:
    files = []
    extra = {"robots/JAXON_JVRC/JAXON_JVRCmain.wrl": "jvrc_models/JAXON_JVRC/JAXON_JVRCmain.wrl",
             "robots/JAXON_JVRC/license.txt": "jvrc_models/JAXON_JVRC/license.txt"}
    for p in sorted((root / "robots/JAXON_JVRC/convex_hull").glob("*.wrl")):
        extra[f"robots/JAXON_JVRC/convex_hull/{p.name}"] = (
            f"jvrc_models/JAXON_JVRC/convex_hull/{p.name}")
    origins = dict(ORIGINS)
    for dest, path in extra.items():
        origins[dest] = (*CHOREONOID, path, JSK)
    for dest, (repo, commit, path, licence) in sorted(origins.items()):
        data = (root / dest).read_bytes()
        entry = {"dest": dest, "url": RAW.format(repo=repo, commit=commit, path=path),
                 "repo": repo, "commit": commit, "path": path, "licence": licence,
                 "sha256": hashlib.sha256(data).hexdigest(), "bytes": len(data)}
        if dest in DERIVED:
            entry["derive"] = DERIVED[dest]
        files.append(entry)
    out = Path(__file__).resolve().parents[1] / "hmimic/data/sources.json"
    out.write_text(json.dumps({"version": 1, "files": files}, indent=1) + "\n")
    print(f"wrote {out} ({len(files)} files)")


if __name__ == "__main__":
    main(Path(sys.argv[1] if len(sys.argv) > 1 else "../shared/data"))
