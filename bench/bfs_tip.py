#!/usr/bin/python3
"""bfs_tip.py - what is at the front of examples/bfs.c's 2D step clot when it grows: bench/bfs_tip.c's
tips.csv (the state the switch saw in each particle that turned solid) and the run's frames (fields
velocity, solid, ssr, amp; sph_run_thrombus_fields).
Tip solids: the rows of tips.csv within TIP_MM (default 1) of the largest x of any solid after their step
(x_tip; with one clot, the step clot's tip). Per bin of BIN s (default 0.25): their count and medians of
y, SSR, the shear stress mu SSR, the speed, th / C_th*, rp and ap [/ml], bp / C_bp*, fi, and the fraction that
was amplified (amp > 1) at the step before. From the frames of the bin: the step clot (the solids joined,
through pairs nearer than 2h, the bonding distance, to a solid within 2h of the step face x = L1, y < S),
its tip (its solid of largest x), and the fluid within 2h of the tip: median (range) SSR, the fraction
amplified.
Usage: [BIN=0.25] [TIP_MM=1] [CBP=2e7] python3 bench/bfs_tip.py run_folder [dx=5e-4]"""
import os, re, sys
import numpy as np
from vtk import vtkXMLUnstructuredGridReader
from vtk.util.numpy_support import vtk_to_numpy

L1, S, MU, CTH = 20e-3, 2.5e-3, 3.5e-3, 9.11e-7  # [m], [m], [Pa s], C_th* [mol/m^3]

def frames(folder):
    pvd = open(os.path.join(folder, 'bfs.pvd')).read()
    return [(float(t), os.path.join(folder, f)) for t, f in
            re.findall(r'timestep="([^"]+)"[^>]*file="([^"]+)"', pvd)]

def load(path):
    r = vtkXMLUnstructuredGridReader(); r.SetFileName(path); r.Update()
    g = r.GetOutput(); pd = g.GetPointData()
    d = {'x': vtk_to_numpy(g.GetPoints().GetData())[:, :2].copy()}
    if pd.GetArray('ssr') is None: return None  # a frame of the flow stage written before the field
    for k in ('velocity', 'th', 'fi', 'ap', 'bp', 'solid', 'ssr', 'amp'):
        d[k] = vtk_to_numpy(pd.GetArray(k)).copy()
    d['speed'] = np.hypot(d['velocity'][:, 0], d['velocity'][:, 1])
    return d

def step_clot(d, h2):
    """indices of the step clot's solids (connected within h2 to one within h2 of the face)"""
    sol = np.flatnonzero(d['solid'] > 0)
    if sol.size == 0: return sol
    xs = d['x'][sol]
    seed = (np.abs(xs[:, 0] - L1) < h2) & (xs[:, 1] < S + h2)
    near = np.linalg.norm(xs[:, None, :] - xs[None, :, :], axis=2) < h2
    on = seed.copy(); grow = True
    while grow:
        nxt = on | near[on].any(axis=0); grow = nxt.sum() > on.sum(); on = nxt
    return sol[on]

def main():
    if len(sys.argv) < 2: sys.exit(__doc__)
    folder = sys.argv[1]
    dx = float(sys.argv[2].split('=')[1]) if len(sys.argv) > 2 else 5e-4
    h2 = 2 * 1.3 * dx
    cbp = float(os.environ.get('CBP', '2e7')) * 1e6
    binw = float(os.environ.get('BIN', '0.25')); tip_r = float(os.environ.get('TIP_MM', '1')) * 1e-3
    rows = {}
    def row(t):
        return rows.setdefault(int(np.ceil((t - 0.75) / binw - 1e-9)), {'v': [], 'fl': [], 'tip': []})
    tips = np.genfromtxt(os.path.join(folder, 'tips.csv'), delimiter=',', names=True)
    for r in np.atleast_1d(tips):
        if r['x'] < r['x_tip'] - tip_r: continue
        row(r['t'])['v'].append([r['y'], r['ssr'], MU * r['ssr'], r['speed'], r['th'] / CTH, r['rp'] / 1e6,
                                 r['ap'] / 1e6, r['bp'] / cbp, r['fi'] * 1e6, r['amp'] > 1])
    for t, f in frames(folder):
        if t < 0.75 + 1e-9: continue
        d = load(f)
        if d is None: continue
        sc = step_clot(d, h2)
        if not sc.size: continue
        tip = sc[np.argmax(d['x'][sc, 0])]
        rw = row(t); rw['tip'].append((d['x'][tip, 0] - L1) * 1e3)
        fl = np.flatnonzero((d['solid'] == 0) & (np.linalg.norm(d['x'] - d['x'][tip], axis=1) < h2))
        rw['fl'] += [[d['ssr'][j], d['amp'][j] > 1] for j in fl]
    print('| t [s] | tip x - L1 [mm] (frames) | tip solids | y [mm] | SSR [1/s] | mu SSR [Pa] | '
          'speed [mm/s] | th / C_th* | rp [/ml] | ap [/ml] | bp / C_bp* | fi [nM] | amplified | '
          'fluid by the tip: SSR [1/s] | amplified |')
    print('|' + '---|' * 15)
    for b in sorted(rows):
        rw = rows[b]; t0 = 0.75 + (b - 1) * binw
        fl = np.array(rw['fl']) if rw['fl'] else np.zeros((0, 2))
        flt = ('%.1f (%.1f - %.1f)' % (np.median(fl[:, 0]), fl[:, 0].min(), fl[:, 0].max()) if len(fl)
               else '-', '%.0f %%' % (100 * fl[:, 1].mean()) if len(fl) else '-')
        tp = '%.1f - %.1f' % (min(rw['tip']), max(rw['tip'])) if rw['tip'] else '-'
        if not rw['v']:
            print('| %.2f - %.2f | %s | 0 |%s %s | %s |' % (t0, t0 + binw, tp, ' - |' * 10, *flt)); continue
        v = np.array(rw['v'], dtype=float); m = np.median(v, axis=0)
        print('| %.2f - %.2f | %s | %d | %.2f | %.1f (%.1f - %.1f) | %.3f | %.1f | %.1f | %.3g | %.3g | '
              '%.2f | %.0f | %.0f %% | %s | %s |' % (t0, t0 + binw, tp, len(v), m[0] * 1e3, m[1], v[:, 1].min(),
              v[:, 1].max(), m[2], m[3] * 1e3, m[4], m[5], m[6], m[7], m[8], 100 * v[:, 9].mean(), *flt))

main()
