"""Plan a path, export the trajectory (CSV, NPZ, JSON), a self-contained HTML preview that opens
offline from file://, and the plots.

Run: python examples/export_preview.py [OUT_DIR]
"""

import sys
from pathlib import Path

from kinematics import iiwa14
from planner import plan, read_trajectory
from planner.path import demo_waypoints
from planner.viz import save_plots, save_preview

out = Path(sys.argv[1] if len(sys.argv) > 1 else "export-preview")
out.mkdir(parents=True, exist_ok=True)
p = plan(iiwa14(), demo_waypoints()[:4], speed_scale=0.8)
for ext in (".csv", ".npz", ".json"):
    p.trajectory.save(out / f"trajectory{ext}")
    back = read_trajectory(out / f"trajectory{ext}")
    assert (back.q == p.trajectory.q).all()
save_preview(p, out / "preview.html")
save_plots(p, out / "plots")
print(f"wrote {out}/trajectory.(csv|npz|json), {out}/preview.html and {out}/plots/*.png")
