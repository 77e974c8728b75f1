#!/usr/bin/env python3
"""bfs_profiles.py - examples/bfs.c dim=3 runs against bench/ref_expansion.c's steady field: time-mean u_x
over a run's frames in [t0, t1] (bfs.pvd), in r bins of 0.75 mm at five stations (5 mm before the step,
8, 30, 50, 70 mm past it; slabs one dx wide), each against the reference's field (r-weighted over the
bin), with the RMS and largest difference, the axis and the two outer bins; then the eddy's azimuthal
structure: bfs.c's wall layer (R2 - r < dx) time-averaged per quadrant, the last backflow-to-forward
change per quadrant, and the jet's offset from the axis (the u_x^2-weighted centroid of u_x > 0).
Needs python3 with numpy and vtk (Debian: python3-numpy python3-vtk9; /usr/bin/python3).
Usage: python3 bench/bfs_profiles.py REF_FIELD t0 t1 RUN_DIR [RUN_DIR ...]
  REF_FIELD: out/ref_expansion 0.25 2 0 1e-7 REF_FIELD > ref.txt (its field at t_end)
  RUN_DIR: bfs.c's out= folder (bfs.pvd, frame_NNNN.vtu); dx is read from its first frame's spacing
           argument in RUN_DIR/../RUN_DIR.log if present, else given as RUN_DIR:dx_m"""
import sys, numpy as np, xml.etree.ElementTree as ET
import vtk
from vtk.util.numpy_support import vtk_to_numpy

L1, R1, R2 = 20e-3, 5e-3, 7.5e-3
ST = [-5e-3, 8e-3, 30e-3, 50e-3, 70e-3]
RB = np.arange(0, R2 + 1e-9, 0.75e-3)

def ref_profiles(path):
    f = open(path); hd = f.readline().split(); h = float(hd[1]); I, J = int(hd[2]), int(hd[3])
    ux = np.loadtxt(f)[:, 0].reshape(I + 1, J + 1); out = []
    for xs in ST:
        i = (L1 + xs) / h; i0 = int(i); fi = i - i0; col = (1 - fi) * ux[i0] + fi * ux[i0 + 1]; row = []
        for k in range(len(RB) - 1):
            r = np.linspace(RB[k], RB[k + 1], 41)[1:-1]; v = np.interp(r, np.arange(J + 1) * h, col)
            row.append((v * r).sum() / r.sum())
        out.append(np.array(row))
    return out

def run(d, dx, t0, t1, ref):
    ds = [(float(e.get('timestep')), e.get('file')) for e in ET.parse(d + '/bfs.pvd').getroot().iter('DataSet')]
    acc = np.zeros((len(ST), len(RB) - 1)); cnt = np.zeros_like(acc); nb = int(100e-3 / dx)
    wa = np.zeros((4, nb)); wc = np.zeros((4, nb)); off = []; nf = 0
    for t, f in ds:
        if t < t0 - 1e-9 or t > t1 + 1e-9: continue
        r = vtk.vtkXMLUnstructuredGridReader(); r.SetFileName(d + '/' + f); r.Update(); o = r.GetOutput()
        x = vtk_to_numpy(o.GetPoints().GetData()); u = vtk_to_numpy(o.GetPointData().GetArray('velocity'))
        rr = np.hypot(x[:, 1], x[:, 2]); nf += 1
        for k, xs in enumerate(ST):
            s = np.abs(x[:, 0] - L1 - xs) < 0.5 * dx
            b = np.digitize(rr[s], RB) - 1; ok = (b >= 0) & (b < len(RB) - 1)
            np.add.at(acc[k], b[ok], u[s, 0][ok]); np.add.at(cnt[k], b[ok], 1)
        q = ((np.arctan2(x[:, 2], x[:, 1]) + np.pi / 4) % (2 * np.pi) // (np.pi / 2)).astype(int)
        m = (R2 - rr < dx) & (x[:, 0] > L1); b = ((x[m, 0] - L1) / dx).astype(int); ok = b < nb
        np.add.at(wa, (q[m][ok], b[ok]), u[m, 0][ok]); np.add.at(wc, (q[m][ok], b[ok]), 1)
        row = []
        for xs in (10e-3, 30e-3, 50e-3, 70e-3):
            s = np.abs(x[:, 0] - L1 - xs) < dx; w = np.clip(u[s, 0], 0, None) ** 2
            row.append(np.hypot((w * x[s, 1]).sum(), (w * x[s, 2]).sum()) / w.sum() if w.sum() > 0 else np.nan)
        off.append(row)
    print('%s (dx %.3g mm, %d frames, %.2f - %.2f s): mean u_x [m/s], r bins of 0.75 mm from the axis' %
          (d, dx * 1e3, nf, t0, t1))
    for k, xs in enumerate(ST):
        a = np.where(cnt[k] > 0, acc[k] / np.maximum(cnt[k], 1), np.nan); b = ref[k]
        ok = ~np.isnan(a) & ((RB[1:] <= R1 + 1e-9) if xs < 0 else True)
        dd = a[ok] - b[ok]
        print('  %+5.1f mm: %s\n      ref: %s\n      RMS %.4f, max %.4f; axis %.3f (ref %.3f); outer bins %+.3f %+.3f '
              '(ref %+.3f %+.3f)' % (xs * 1e3, ' '.join('%6.3f' % v for v in a), ' '.join('%6.3f' % v for v in b),
                                     np.sqrt((dd * dd).mean()), np.abs(dd).max(), a[0], b[0], a[-2], a[-1], b[-2], b[-1]))
    last = lambda v: (np.where(v < 0)[0].max() + 1) * dx * 1e3 if (v < 0).any() else 0.0
    ux = wa / np.maximum(wc, 1); al = wa.sum(0) / np.maximum(wc.sum(0), 1)
    print('  wall layer, time mean: last backflow per quadrant (+y, +z, -y, -z) %s mm, all azimuth %.1f mm' %
          (' '.join('%.1f' % last(ux[k]) for k in range(4)), last(al)))
    print('  jet offset from the axis at 10/30/50/70 mm (mean of frames): %s mm' %
          ' '.join('%.2f' % (v * 1e3) for v in np.nanmean(np.array(off), 0)))

if len(sys.argv) < 5: sys.exit(__doc__)
ref = ref_profiles(sys.argv[1]); t0, t1 = float(sys.argv[2]), float(sys.argv[3])
for a in sys.argv[4:]:
    d, _, dxs = a.partition(':')
    if not dxs:
        try: dxs = open(d.rstrip('/') + '.log').read(600).split('dx=')[1].split()[0]
        except (OSError, IndexError): sys.exit('bfs_profiles: %s: give the spacing as %s:dx_m' % (d, d))
    run(d.rstrip('/'), float(dxs), t0, t1, ref)
