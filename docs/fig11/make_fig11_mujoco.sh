#!/usr/bin/env bash
# Fig. 11 against MuJoCo as the plant (`pkm track --plant mujoco`: MuJoCo built from the same
# config, not the project's model) with the computed-torque law's model exact and off by -10 %
# and +10 % in every mass and inertia (controller.model_scale). Writes docs/fig11/table-mujoco.md
# and the JSON beside it. Usage (from the repository root):
#   docs/fig11/make_fig11_mujoco.sh [path/to/pkm]        (default: build/services/pkm/pkm)
set -euo pipefail
PKM=${1:-build/services/pkm/pkm}
CONFIG=deploy/config/hkust-rig.yaml
OUT=docs/fig11
COMMON="--trajectory circle --center 0.30,0.0 --radius 0.08 --duration 5 --seed 1 --plant mujoco"
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT

for S in 0.9 1.0 1.1; do
  # The rig's config with the controller's model scaled (the controller: section is the
  # file's last mapping, so an appended key lands in it).
  cp "$CONFIG" "$TMP/rig-$S.yaml"
  printf '  model_scale: {mass: %s, inertia: %s}\n' "$S" "$S" >> "$TMP/rig-$S.yaml"
  for F in 1 2; do
    "$PKM" track --config "$TMP/rig-$S.yaml" --controller kinematic,computed-torque $COMMON \
        --frequency "$F" --json > "$OUT/track-mujoco-x$S-${F}hz.json"
  done
done

python3 - "$OUT" <<'PY'
import json, sys
out = sys.argv[1]
lines = ["| f (Hz) | controller's model | kinematic RMS (mm) | computed-torque RMS (mm) | computed-torque max (mm) | ratio |",
         "|---|---|---|---|---|---|"]
for f in (1, 2):
    for s in ("0.9", "1.0", "1.1"):
        with open(f"{out}/track-mujoco-x{s}-{f}hz.json") as fh:
            j = json.load(fh)
        assert j["plant"] == "mujoco"
        r = {x["controller"]: x for x in j["runs"]}
        k, c = r["kinematic"], r["computed-torque"]
        assert k["plant_status"] == "ok" and c["plant_status"] == "ok"
        label = {"0.9": "-10 %", "1.0": "exact", "1.1": "+10 %"}[s]
        lines.append(f"| {f} | {label} | {k['rms_error'] * 1e3:.3f} | {c['rms_error'] * 1e3:.3f} | "
                     f"{c['max_error'] * 1e3:.3f} | {k['rms_error'] / c['rms_error']:.1f} |")
with open(f"{out}/table-mujoco.md", "w") as fh:
    fh.write("\n".join(lines) + "\n")
print("\n".join(lines))
PY
