"""Markdown table of bench/tiled_glass.sh's outputs (results/tiling/<name>/...).

    /usr/bin/python3 bench/tiled_glass_table.py [results/tiling] NAME...
"""
from __future__ import annotations

import json
import sys
from pathlib import Path


def main(argv: list[str]) -> int:
    root = Path(argv[1]) if len(argv) > 1 else Path("results/tiling")
    names = argv[2:] or sorted(p.name for p in root.iterdir() if (p / "quality.json").exists())
    specs = sorted({f"{f.parts[-5]}:{f.parts[-4]}" for n in names
                    for f in (root / n).glob("scores/*/*/wendland-c2/n32/base.json")})
    head = ["glass", "density scatter", "rho min/max", "E_kin / m", "v_rms / c_s", "lattice order"]
    head += [f"{s.replace(':', ' ')} L1" for s in specs]
    print("| " + " | ".join(head) + " |")
    print("|" + "---|" * len(head))
    for n in names:
        q = json.loads((root / n / "quality.json").read_text())
        row = [n, f"{q['density_rel_scatter']:.2e}",
               f"{q['density_rel_min']:.4f} / {q['density_rel_max']:.4f}",
               f"{q['kinetic_energy_per_mass']:.2e}", f"{q['v_rms_over_sound_speed']:.2e}",
               f"{q['lattice_order']:.2e}"]
        for spec in specs:
            test, scheme = spec.split(":")
            f = root / n / "scores" / test / scheme / "wendland-c2" / "n32" / "base.json"
            if not f.exists():
                row.append("")
                continue
            r = json.loads(f.read_text())
            l1 = r.get("l1") or {}
            row.append(", ".join(f"{k} {v:.4e}" for k, v in sorted(l1.items()) if isinstance(v, float))
                       if r.get("status") == "ok" else r.get("status", "?"))
        print("| " + " | ".join(row) + " |")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
