"""The figure of docs/python.md: fandisk's feature lines over its k1, drawn with matplotlib.

    PYTHONPATH=build/python /usr/bin/python3 python/examples/fandisk_figure.py \
        ../shared/data/fandisk.obj docs/figures/python_fandisk.png
"""
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import featurelines as fl

mesh_path, png = sys.argv[1], sys.argv[2]
V, F = fl.read_mesh(mesh_path)
r = fl.extract(V, F)

fig = plt.figure(figsize=(10, 4.5))
# Left: the vertices coloured by k1 (clipped to the 2nd..98th percentile); right: the lines by
# kind (matplotlib's 3-D axes cannot draw lines over a surface reliably, so they are apart).
k = np.clip(r.k1, *np.percentile(r.k1, [2, 98]))
ax = fig.add_subplot(1, 2, 1, projection="3d")
ax.scatter(V[:, 0], V[:, 1], V[:, 2], c=k, cmap="coolwarm", s=1, linewidths=0)
ax.set_axis_off()
ax.set_title("k1 per vertex (red convex, blue concave)")
ax2 = fig.add_subplot(1, 2, 2, projection="3d")
colour = {"convex": "tab:red", "concave": "tab:blue", "inflection": "tab:green"}
for line in r.lines:
    p = np.vstack([line.points, line.points[:1]]) if line.closed else line.points
    ax2.plot(p[:, 0], p[:, 1], p[:, 2], color=colour[line.kind],
             lw=1.6 if line.continuity == "C0" else 1.0, ls="-" if line.continuity == "C0" else "--")
for a in (ax, ax2):
    a.view_init(elev=25, azim=-60)
    a.set_box_aspect(np.ptp(V, axis=0))
ax2.set_axis_off()
ax2.set_title(f"{len(r.lines)} lines: C0 solid, C1 dashed")
fig.tight_layout()
fig.savefig(png, dpi=110)
print(f"wrote {png}: {len(r.lines)} lines, "
      f"{sum(l.continuity == 'C0' for l in r.lines)} C0")
