"""jam.correlations against brute-force numpy line correlations and windows
of a tiny hand-built frame (docs/analysis.md, "Definitions as implemented",
"Window correlations"), and against the run's own files."""

import numpy as np
import pytest

import jam


def lattice_frame(strain, seed=5):
    """16 disks, one per 2 x 2 cell of an 8 x 8 box (no two centres share
    a grid box of side 0.5), random nonaffine velocities."""
    rng = np.random.default_rng(seed)
    L, m = 8.0, 4
    ix, iy = np.meshgrid(np.arange(m), np.arange(m))
    x = (ix.ravel() + rng.uniform(0.1, 0.9, m * m)) * (L / m)
    y = (iy.ravel() + rng.uniform(0.1, 0.9, m * m)) * (L / m)
    n = m * m
    return {"L": L, "strain": strain, "x": x, "y": y,
            "diameter": np.where(np.arange(n) % 2 == 0, 1.0, 1.4),
            "vx": rng.normal(size=n), "vy": rng.normal(size=n)}


def brute_force_line(f, h_max):
    L = f["L"]
    n = int(np.ceil(L / h_max))
    m = np.zeros((n, n))
    vx = np.zeros((n, n))
    vy = np.zeros((n, n))
    cx = np.minimum((f["x"] * n / L).astype(int), n - 1)
    cy = np.minimum((f["y"] * n / L).astype(int), n - 1)
    assert len(set(zip(cx, cy))) == len(cx)
    m[cy, cx], vx[cy, cx], vy[cy, cx] = 1.0, f["vx"], f["vy"]
    M, Sxx, Syy = np.zeros(n), np.zeros(n), np.zeros(n)
    for k in range(n):  # S(k) = sum_rows sum_i a(i) b(i + k), periodic in x
        M[k] = np.sum(m * np.roll(m, -k, axis=1))
        Sxx[k] = np.sum(vx * np.roll(vx, -k, axis=1))
        Syy[k] = np.sum(vy * np.roll(vy, -k, axis=1))
    with np.errstate(invalid="ignore", divide="ignore"):
        cxx, cyy = Sxx / M, Syy / M
    half = np.mean(f["vx"] ** 2 + f["vy"] ** 2) / 2
    return {"x": np.arange(n) * L / n, "g_x": cxx / cxx[0], "g_y": cyy / cyy[0],
            "g": (cxx - cyy) / half, "pairs": M.astype(np.int64)}


def brute_force_windows(f, centres, dr=1.0):
    L, delta = f["L"], f["L"] * (f["strain"] % 1.0)
    K = int(np.floor(L / (2 * dr)))
    rot2, div2, count = np.zeros(K), np.zeros(K), np.zeros(K, dtype=np.int64)
    for j in range(centres):
        for i in range(centres):
            c = ((i + 0.5) * L / centres, (j + 0.5) * L / centres)
            dx, dy = f["x"] - c[0], f["y"] - c[1]
            ny = np.round(dy / L)
            dx, dy = dx - ny * delta, dy - ny * L
            dx -= L * np.round(dx / L)
            rho = np.hypot(dx, dy)
            nx, nyv = dx / rho, dy / rho
            omega_i = -nyv * f["vx"] + nx * f["vy"]
            d_i = nx * f["vx"] + nyv * f["vy"]
            k = np.floor(rho / dr).astype(int)
            for a in range(K):
                sel = (k == a) & (rho > 0)
                if sel.sum() > 0:
                    rot2[a] += omega_i[sel].sum() ** 2 / sel.sum()
                    div2[a] += d_i[sel].sum() ** 2 / sel.sum()
                    count[a] += 1
    half = np.mean(f["vx"] ** 2 + f["vy"] ** 2) / 2
    return {"r": (np.arange(K) + 0.5) * dr, "c_rot": rot2 / count / half,
            "c_div": div2 / count / half, "windows": count}


@pytest.mark.parametrize("strain", [0.0, 0.3, 0.77])
def test_one_frame_against_brute_force(strain):
    f = lattice_frame(strain)
    got = jam.correlations(f, grid_h=0.5, centres=3)
    assert got["frames"] == 1 and got["L"] == 8.0
    want = brute_force_line(f, 0.5)
    line = got["corr"]
    assert line["n"] == 16 and line["pairs"].dtype == np.int64
    assert np.array_equal(line["pairs"], want["pairs"])
    for key in ("x", "g_x", "g_y", "g"):
        np.testing.assert_allclose(line[key], want[key], rtol=1e-10, atol=1e-12, err_msg=key)
    np.testing.assert_allclose(line["c_ne_se"] + line["c_se_ne"], line["g"], atol=1e-12)
    want = brute_force_windows(f, 3)
    w = got["windows"]
    assert np.array_equal(w["windows"], want["windows"])
    for key in ("r", "c_rot", "c_div"):
        np.testing.assert_allclose(w[key], want[key], rtol=1e-10, err_msg=key)
    np.testing.assert_allclose(w["c_rot_over_c_div"], w["c_rot"] / w["c_div"])


def test_pooling_and_the_affine_flow():
    a, b = lattice_frame(0.2, seed=1), lattice_frame(0.2, seed=2)
    both = jam.correlations([a, b], centres=2)
    assert both["frames"] == 2 and both["corr"]["frames"] == 2
    # The same frames with full velocities at a shear rate: u(y) is removed.
    rate = 0.3
    sheared = [{**f, "shear_rate": rate, "vx": f["vx"] + rate * (f["y"] - f["L"] / 2)} for f in (a, b)]
    again = jam.correlations(sheared, centres=2)
    np.testing.assert_allclose(again["corr"]["g"], both["corr"]["g"], rtol=1e-9, atol=1e-12)
    only = jam.correlations(a, windows=False)
    assert only["windows"] is None and only["corr"] is not None


def test_a_run_s_frames(tiny_run):
    out, _, _ = tiny_run
    from_file = jam.correlations(out / "frames.xyz", centres=4)
    frames = jam.read_frames(out / "frames.xyz")
    from_dicts = jam.correlations(frames, centres=4)
    assert from_file["frames"] == len(frames)
    for key in ("g", "g_x", "g_y", "pairs"):
        np.testing.assert_array_equal(from_file["corr"][key], from_dicts["corr"][key])
    np.testing.assert_array_equal(from_file["windows"]["c_rot"], from_dicts["windows"]["c_rot"])
    assert from_file["corr"]["g_x"][0] == 1.0


def test_refusals(tiny_run, tmp_path):
    out, _, _ = tiny_run
    still = tmp_path / "still.xyz"
    still.write_text('2\nLattice="5 0 0 0 5 0 0 0 1" Properties=pos:R:3:diameter:R:1\n'
                     "1 1 0 1\n3 3 0 1.4\n")
    with pytest.raises(ValueError, match="no frame has velocities"):
        jam.correlations(still)
    with pytest.raises(ValueError, match="frame 0 has no vx"):
        jam.correlations({**lattice_frame(0.0), "vx": None})
    with pytest.raises(ValueError, match="frame 0 has no L"):
        jam.correlations({"x": [1.0]})
    with pytest.raises(TypeError, match="expected a path"):
        jam.correlations(3)
    with pytest.raises(FileNotFoundError):
        jam.correlations(out / "missing.xyz")
