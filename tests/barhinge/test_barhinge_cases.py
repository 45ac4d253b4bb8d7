"""The bar-and-hinge model on cases with known answers: a single fold under a load, the
Miura's rigid-folding path (Schenk & Guest), a Kresling cell's bistable energy landscape
(the truss model), and the arc-length solver through the Kresling snap."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from scipy.optimize import brentq

from origami.barhinge import (
    barhinge_model,
    model_from_pattern,
    solve_arclength,
    solve_displacement,
    solve_force,
)
from origami.barhinge.reference import (
    kresling_states,
    kresling_truss_energy,
    kresling_vertices,
    miura_rigid_force,
)
from origami.kinematics.miura import (
    miura_cell_dimensions,
    miura_edge_fold_angles,
    miura_pattern,
    miura_poisson_ratio,
    miura_positions,
)


# ----------------------------------------------------------------------- a single fold
def _single_fold(k=0.05, h=0.8):
    x = np.array([[0.0, 0, 0], [1, 0, 0], [0.5, h, 0], [0.5, -0.7, 0]])
    m = barhinge_model(x, [[0, 1, 2], [1, 0, 3]], young=1e9, thickness=1e-3, poisson=0.3,
                       fold_stiffness=k)  # hinge k = 0.05 N m/rad/m x 1 m
    fixed = np.r_[0:6, 9:12]  # a, b and the fixed flap's apex d
    return m, fixed


def test_single_fold_small_moment_rotates_by_M_over_k():
    m, fixed = _single_fold()
    k, h = m.hinge_k[0], 0.8
    F = np.zeros(m.ndof)
    F[8] = 1.0  # upward dead load on the free apex c: moment F h cos(rho) about the fold
    lam = 1e-5
    p = solve_force(m, fixed, F, [lam])
    rho = m.fold_angles(p.positions[-1])[0]
    np.testing.assert_allclose(rho, lam * h / k, rtol=1e-4)  # M / k (cos rho = 1 - 1e-8)


@pytest.mark.parametrize("target_deg", [30.0, 75.0])
def test_single_fold_large_rotation_solves_k_rho_equal_F_h_cos_rho(target_deg):
    """Large rotation with the exact dihedral gradient: k rho = F h cos(rho) for a dead
    vertical load on the apex (the lever arm shrinks as the flap turns)."""
    m, fixed = _single_fold()
    k, h = m.hinge_k[0], 0.8
    rho_t = np.radians(target_deg)
    lam_t = k * rho_t / (h * np.cos(rho_t))
    F = np.zeros(m.ndof)
    F[8] = 1.0
    p = solve_force(m, fixed, F, np.linspace(0, lam_t, 25)[1:])
    x = p.positions[-1]
    rho = m.fold_angles(x)[0]
    # exact for any bar stretch: the bars' forces pass through the axis (no moment)
    np.testing.assert_allclose(k * rho, lam_t * x[2, 1], rtol=1e-9)
    # against the ideal (inextensible) flap: within the bars' strain, F / (E t)
    expect = brentq(lambda r: k * r - lam_t * h * np.cos(r), 0, np.pi / 2)
    np.testing.assert_allclose(rho, expect, atol=2e-6)
    np.testing.assert_allclose(rho, rho_t, atol=2e-6)


def test_single_fold_turned_past_ninety_degrees_by_displacement_control():
    """Drive the apex's y from h cos(20 deg) to h cos(150 deg); the reaction F_y balances the
    hinge: k rho = -F_y z_c (moment about the fold axis)."""
    m, fixed = _single_fold()
    k, h = m.hinge_k[0], 0.8
    ang = np.radians(np.linspace(20, 150, 53))
    ys = h * np.cos(ang)
    x0 = m.nodes.copy()
    x0[2] = [0.5, ys[0], h * np.sin(ang[0])]  # start off the flat (symmetric) branch
    p = solve_displacement(m, fixed, [7], 1.0, ys - ys[0], x0=x0)
    rho = np.array([m.fold_angles(x)[0] for x in p.positions])
    zc = p.positions[:, 2, 2]
    np.testing.assert_allclose(k * rho, -p.force * zc, rtol=0, atol=2 * h * p.residual.max())
    np.testing.assert_allclose(np.degrees(rho[-1]), 150.0, atol=1e-4)


# ---------------------------------------------------------------- Miura rigid folding
MI, NJ, A, B, AL = 2, 2, 1.0, 1.0, np.radians(60)


def _miura(theta0):
    cp = miura_pattern(MI, NJ, A, B, AL)
    x = miura_positions(MI, NJ, A, B, AL, theta0)
    # rigid folding needs panels and bars much stiffer than the folds (0.01 N m/rad): panels
    # 1e4 x Filipov's law, bars E t = 1e7 N/m; the elastic deviation from rigid folding then
    # scales as 1/E (measured 9e-8 relative in L at E t = 1e6, 10x less here)
    m = model_from_pattern(cp, x, young=1e10, thickness=1e-3, poisson=0.3, fold_stiffness=0.01,
                           panel_factor=1e4)
    nx = 2 * MI + 1

    def vid(i, j):
        return j * nx + i

    left = [vid(0, j) for j in range(2 * NJ + 1)]
    right = [vid(2 * MI, j) for j in range(2 * NJ + 1)]
    fixed = np.r_[3 * np.array(left), 3 * vid(0, 0) + 1, 3 * vid(0, 0) + 2,
                  3 * vid(0, 2 * NJ) + 2]
    return cp, m, fixed, 3 * np.array(right), vid


def test_miura_follows_the_rigid_folding_path_with_near_zero_stretching():
    th0 = np.radians(30)
    cp, m, fixed, driven, vid = _miura(th0)
    thetas = np.radians(np.linspace(30, 55, 11))
    X = np.array([2 * MI * miura_cell_dimensions(A, B, AL, t)["S"] for t in thetas])
    p = solve_displacement(m, fixed, driven, 1.0, X - X[0])
    fold = m.hinge_kind == "fold"
    for t, x in zip(thetas, p.positions, strict=True):
        Ly = x[vid(0, 2 * NJ), 1] - x[vid(0, 0), 1]
        L = miura_cell_dimensions(A, B, AL, t)["L"]
        np.testing.assert_allclose(Ly, 2 * NJ * L, rtol=1e-6)
        ref = miura_edge_fold_angles(cp, AL, t)[m.hinge_edge[fold]]
        np.testing.assert_allclose(m.fold_angles(x)[fold], ref, atol=1e-6)
        panels = m.fold_angles(x)[~fold]
        assert np.abs(panels).max() < 1e-6  # panels stay flat along rigid folding
        en = m.energies(x)
        assert en["bars"] + en["panels"] <= 1e-5 * max(en["total"], 1e-300)
    # the force along the path is the rigid-folding fold energy's derivative
    xf = cp.vertices_coords
    e = cp.edges_vertices[m.hinge_edge[fold]]
    zig = np.abs(xf[e[:, 1], 0] - xf[e[:, 0], 0]) > 1e-9
    kf = m.hinge_k[fold]
    ref_F, ref_E = miura_rigid_force(MI, A, B, AL, thetas, th0, kf[zig], kf[~zig])
    np.testing.assert_allclose(p.energy, ref_E, rtol=1e-5, atol=1e-12)
    np.testing.assert_allclose(p.force[1:], ref_F[1:], rtol=1e-4)


def test_miura_poisson_ratio_matches_schenk_guest():
    for deg in (20.0, 40.0, 60.0):
        th = np.radians(deg)
        cp, m, fixed, driven, vid = _miura(th)
        dX = -1e-5
        p = solve_displacement(m, fixed, driven, 1.0, [0.0, dX])
        y0, y1 = p.positions
        S0 = y0[driven // 3, 0].mean() - y0[vid(0, 0), 0]
        Ly = [y[vid(0, 2 * NJ), 1] - y[vid(0, 0), 1] for y in (y0, y1)]
        nu = -((Ly[1] - Ly[0]) / Ly[0]) / (dX / S0)
        np.testing.assert_allclose(nu, miura_poisson_ratio(AL, th), rtol=2e-3)


# ------------------------------------------------------------------ Kresling bistability
N, R, H0, P0 = 6, 1.0, 1.5, np.radians(100)


def _kresling(stiff_polygons=True, fold_stiffness=0.0):
    x, faces = kresling_vertices(N, R, H0, P0)
    m = barhinge_model(x, faces, young=1e3, thickness=1e-2, poisson=1 / 3,
                       fold_stiffness=fold_stiffness)
    poly = (m.bars[:, 0] < N) == (m.bars[:, 1] < N)
    if stiff_polygons:  # the truss reference has rigid polygons
        m = dataclasses.replace(m, bar_k=np.where(poly, m.bar_k * 1e4, m.bar_k))
    fixed = np.arange(3 * N)
    driven = 3 * np.arange(N, 2 * N) + 2
    diag = ~poly
    a_bar = diag & (m.bars[:, 1] - m.bars[:, 0] == N)
    return m, fixed, driven, m.bar_k[a_bar][0], m.bar_k[diag & ~a_bar][0], m.bar_rest[a_bar][0], \
        m.bar_rest[diag & ~a_bar][0]


def test_kresling_energy_landscape_has_the_two_truss_minima():
    (h0, _), (h1, p1) = kresling_states(N, R, H0, P0)
    m, fixed, driven, ka, kb, a, b = _kresling()
    hs = np.linspace(h0 + 0.1, h1 - 0.1, 41)
    p = solve_displacement(m, fixed, driven, 1.0, hs - H0)
    ref, _ = kresling_truss_energy(N, R, a, b, ka, kb, hs)
    # polygons 1e4 x stiffer than the diagonals, not rigid: the model has more freedom than
    # the reference, so its energy is lower, by about the stiffness ratio
    np.testing.assert_allclose(p.energy, ref, rtol=1e-5, atol=1e-9 * ref.max())
    assert (p.energy <= ref * (1 + 1e-12) + 1e-15).all()
    # two minima: zero energy at h0 and h1, a barrier between
    inner = p.energy[1:-1]
    minima = np.flatnonzero((inner < p.energy[:-2]) & (inner < p.energy[2:])) + 1
    np.testing.assert_allclose(sorted(hs[minima]), sorted([h1, h0]), atol=np.ptp(hs) / 40)
    assert p.energy[minima].max() < 1e-3 * p.energy.max()
    # the reaction is dE/dh of the minimised energy (central differences, step 1e-5)
    for i in (3, 12, 25, 37):
        d = 1e-5
        q = solve_displacement(m, fixed, driven, 1.0, [0.0, -d, d], x0=p.positions[i])
        np.testing.assert_allclose((q.energy[2] - q.energy[1]) / (2 * d), p.force[i],
                                   rtol=1e-5, atol=1e-8)
    # the second minimum is stress-free in the model too: twist there is phi1
    top = p.positions[np.argmin(np.abs(hs - h1))][N:]
    twist = np.arctan2(top[0, 1], top[0, 0])
    np.testing.assert_allclose(twist, p1, atol=0.03)


def test_arclength_passes_the_kresling_snap_and_stays_on_the_equilibrium_path():
    m, fixed, driven, *_ = _kresling(fold_stiffness=1e-3)
    F = np.zeros(m.ndof)
    F[driven] = -1.0  # compress the top ring
    pa = solve_arclength(m, fixed, F, increments=300, lambda0=0.002, max_displacement=0.55)
    assert pa.displacement[-1] > 0.5  # went through the snap to the second state
    lam = pa.load_factor
    dl = np.diff(lam)
    peak = int(np.argmax(dl < 0))  # the load limit: the load falls while the top moves on
    assert peak > 0 and (dl[peak:] > 0).any() and (np.diff(pa.displacement) > 0).all()
    assert (pa.residual <= 1e-9 * max(1.0, abs(F).max())).all()
    # every arc-length state is the displacement-controlled equilibrium at its height
    u = -pa.displacement[1::3]
    pd = solve_displacement(m, fixed, driven, 1.0, u)
    np.testing.assert_allclose(-pd.force, pa.force[1::3], atol=1e-6 * np.abs(pa.force).max())
    # load control cannot follow the falling branch: past the limit load it jumps (snaps)
    pf = solve_force(m, fixed, F, np.linspace(0, 1.05 * lam[peak], 22)[1:])
    jumps = np.diff(pf.displacement)
    assert jumps.max() > 20 * np.median(jumps)
    assert pf.displacement[-1] > pa.displacement[peak] + 0.1


def test_equilibrium_path_saves_csv_and_json(tmp_path):
    import json

    m, fixed = _single_fold()
    F = np.zeros(m.ndof)
    F[8] = 1.0
    p = solve_force(m, fixed, F, [0.01, 0.02])
    csv = p.save(tmp_path / "path.csv")
    head = csv.read_text().splitlines()[0].split(",")
    assert head[:2] == ["displacement_m", "force_N"]
    data = np.loadtxt(csv, delimiter=",", skiprows=1)
    np.testing.assert_allclose(data[:, 1], p.force, rtol=1e-11)
    doc = json.loads(p.save(tmp_path / "path.json").read_text())
    assert doc["units"]["force"] == "N" and doc["method"].startswith("load control")
    with pytest.raises(Exception, match="csv or .json"):
        p.save(tmp_path / "path.txt")
