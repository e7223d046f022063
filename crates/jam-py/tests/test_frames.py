"""read_frames gives numpy arrays; statics of a hand-built frame against a
brute-force numpy computation of the model's sums (docs/model.md,
"Observables")."""

import numpy as np
import pytest

import jam


def test_read_frames_gives_numpy_arrays(tiny_run):
    out, summary, _ = tiny_run
    frames = jam.read_frames(out / "frames.xyz")
    assert len(frames) == 30  # strain 0.01 to 0.3 every 0.01, transient included
    for f in frames:
        assert f["n"] == summary["n"] == 64
        assert f["L"] == summary["L"]
        for key in ("x", "y", "diameter", "vx", "vy"):
            assert isinstance(f[key], np.ndarray) and f[key].dtype == np.float64
            assert f[key].shape == (64,)
        for key in ("id", "species", "type_id"):
            assert f[key].dtype == np.int64
        assert np.array_equal(f["species"], f["type_id"])
        assert np.array_equal(f["id"], np.arange(64))  # frames are in id order
        assert np.all((f["x"] >= 0) & (f["x"] < f["L"]))
        assert set(np.unique(f["diameter"])) == {1.0, 1.4}
        assert np.array_equal(f["species"], (f["diameter"] > 1).astype(np.int64))
    (last,) = jam.read_frames(out / "checkpoint.xyz")
    assert last["strain"] == pytest.approx(0.3)


def write_xyz(path, L, strain, pos, diam):
    """An extended-XYZ frame by hand (the tilted cell of docs/model.md)."""
    delta = L * (strain - np.floor(strain))
    t = float(delta if delta < L / 2 else delta - L)
    lines = [str(len(pos)),
             f'Lattice="{L!r} 0 0 {t!r} {L!r} 0 0 0 1" '
             f"Properties=id:I:1:type_id:I:1:pos:R:3:radius:R:1 strain={strain!r}"]
    for i, ((x, y), d) in enumerate(zip(pos, diam)):
        lines.append(f"{i} {int(d > 1)} {float(x)!r} {float(y)!r} 0 {float(d) / 2!r}")
    path.write_text("\n".join(lines) + "\n")


def brute_force_statics(L, strain, pos, diam):
    """Every pair, Lees-Edwards minimum image, V = (1 - r/d)^2 / 2."""
    n = len(pos)
    delta = L * (strain - np.floor(strain))
    energy, tensor, contacts = 0.0, np.zeros((2, 2)), []
    for i in range(n):
        for j in range(i + 1, n):
            dx, dy = pos[i] - pos[j]
            ny = np.round(dy / L)
            dx, dy = dx - ny * delta, dy - ny * L
            dx -= L * np.round(dx / L)
            r = np.hypot(dx, dy)
            d = (diam[i] + diam[j]) / 2
            if r < d:
                energy += 0.5 * (1 - r / d) ** 2
                f = (1 - r / d) / d  # repulsive, along r_ij
                rij = np.array([dx, dy])
                tensor += np.outer(rij, f * rij / r)
                contacts.append((i, j))
    tensor /= L * L
    alive = set(range(n))
    while True:
        count = {i: 0 for i in alive}
        for i, j in contacts:
            if i in alive and j in alive:
                count[i] += 1
                count[j] += 1
        gone = {i for i, c in count.items() if c < 3}
        if not gone:
            break
        alive -= gone
    c_nr = sum(1 for i, j in contacts if i in alive and j in alive)
    return {
        "E": energy / n, "P_xx": tensor[0, 0], "P_yy": tensor[1, 1], "P_xy": tensor[0, 1],
        "p": (tensor[0, 0] + tensor[1, 1]) / 2, "sigma": -tensor[0, 1],
        "z": 2 * len(contacts) / n, "contacts": len(contacts),
        "z_nr": 2 * c_nr / len(alive) if alive else 0.0, "rattlers": n - len(alive),
    }


@pytest.mark.parametrize("strain", [0.0, 0.37, 0.81, 1.6])
def test_statics_of_a_hand_built_frame_against_brute_force(tmp_path, strain):
    rng = np.random.default_rng(11)
    n, L = 40, 5.5  # dense: many contacts, a few rattlers
    pos = rng.uniform(0, L, size=(n, 2))
    diam = np.where(np.arange(n) < n // 2, 1.0, 1.4)
    path = tmp_path / "frame.xyz"
    write_xyz(path, L, strain, pos, diam)
    (got,) = jam.statics(path)
    want = brute_force_statics(L, strain, pos, diam)
    assert want["contacts"] > n and want["rattlers"] > 0
    for key in ("contacts", "rattlers"):
        assert got[key] == want[key], key
    for key in ("E", "P_xx", "P_yy", "P_xy", "p", "sigma", "z", "z_nr"):
        assert got[key] == pytest.approx(want[key], rel=1e-12, abs=1e-15), key
    assert got["pressure_tensor"][0][1] == pytest.approx(got["P_xy"], rel=1e-12)
    (frame,) = jam.read_frames(path)
    assert frame["strain"] == pytest.approx(strain)
    assert frame["vx"] is None


def test_steps_for_interval_is_the_runs_whole_step_rule():
    """Hand counts: 0.01 / (1e-3 * 0.2) = 50 exactly; 0.3 / (1e-4 * 0.2) is
    14999.999... in floats and must be 15000; 0.01 / (3e-4 * 0.2) = 166.67
    rounds up to 167; a time at zero rate; nothing for no interval."""
    assert jam.steps_for_interval(0.01, 1e-3, 0.2) == 50
    assert jam.steps_for_interval(0.3, 1e-4, 0.2) == 15000
    assert jam.steps_for_interval(0.01, 3e-4, 0.2) == 167
    assert jam.steps_for_interval(0.5, 0.0, 0.2) == 3
    assert jam.steps_for_interval(1e-9, 1e-3, 0.2) == 1
    assert jam.steps_for_interval(0.0, 1e-3, 0.2) == 0
    assert jam.strain_per_step(3e-4, 0.2) == pytest.approx(6e-5, rel=1e-15)
    assert jam.strain_per_step(-3e-4, 0.2) == pytest.approx(6e-5, rel=1e-15)
    assert jam.strain_per_step(0.0, 0.5) == 0.5


def test_box_length_is_the_runs():
    for n, phi, ratio in [(64, 0.8433, 1.4), (65, 0.84, 1.4), (1000, 0.5, 2.0)]:
        small, big = (n + 1) // 2, n // 2
        want = np.sqrt(np.pi * (small + big * ratio**2) / (4 * phi))
        assert jam.box_length(n, phi, ratio) == pytest.approx(want, rel=1e-14)
    with pytest.raises(ValueError, match="phi"):
        jam.box_length(10, -1.0)
