"""Read one jam extended-XYZ frame with ASE and count its contacts with ASE's
own neighbour lists.

Usage: python ase_contacts.py FRAME.xyz

jam's frames are written for ASE and OVITO as docs/model.md ("Extended XYZ")
states. This script checks, with ASE alone, that ASE reads such a frame as
jam means it, and exits with status 1 and a one-line reason when it does not:

- the cell is the Lees-Edwards box as a tilted cell (a2 has an x component),
  periodic in x and y only;
- no atom was given a chemical element (jam's species are in the `type`
  column, which ASE leaves alone; a `species` column would have made them
  sulfur and boron);
- velocities were read (ASE's `get_velocities()`, from the `momenta` column
  at ASE's unit mass for element-less atoms, equals the `velo` column) and
  are not all zero;
- two of ASE's neighbour lists (`neighbor_list` with per-atom cutoffs = radii
  and `NeighborList(radii, skin=0, self_interaction=False, bothways=True)`)
  find the same contacts: pairs with centre distance below r_i + r_j, which
  is jam's contact rule r < (d_i + d_j) / 2.

It prints, one item a line, with floats in Python's shortest round-trip form:

    ase VERSION
    n N
    cell a1x a1y a1z a2x a2y a2z a3x a3y a3z
    velocity vx vy vz        (N lines, in the file's order)
    pair ID_I ID_J           (one line per contact, jam's ids, ID_I < ID_J)
    contacts C               (pairs, each counted once)
    z Z                      (2 C / N)

jam's test crates/jam-core/tests/ase_interop.rs runs it on a sheared frame
and compares each line with jam's own numbers.
"""

import sys

import numpy as np

import ase
import ase.io
from ase.neighborlist import NeighborList, neighbor_list


def fail(why):
    print(f"ase_contacts.py: {why}", file=sys.stderr)
    sys.exit(1)


def main():
    if len(sys.argv) != 2:
        fail("usage: python ase_contacts.py FRAME.xyz")
    atoms = ase.io.read(sys.argv[1], format="extxyz")
    n = len(atoms)
    if n == 0:
        fail("the frame has no particles")

    cell = np.asarray(atoms.cell[:], dtype=float)
    if cell[1, 0] == 0.0:
        fail(f"the cell is not tilted: a2 = {cell[1].tolist()}")
    if list(atoms.pbc) != [True, True, False]:
        fail(f"pbc is {list(atoms.pbc)}, not periodic in x and y only")

    symbols = set(atoms.get_chemical_symbols())
    if symbols & {"S", "B"} or (atoms.numbers != 0).any():
        fail(f"atoms were given chemical elements: {sorted(symbols)}")
    if "type" not in atoms.arrays or not set(atoms.arrays["type"]) <= {"small", "big"}:
        fail("no `type` column with small/big")

    if "momenta" not in atoms.arrays or "velo" not in atoms.arrays:
        fail(f"no velocities: columns are {sorted(atoms.arrays)}")
    velocities = atoms.get_velocities()
    if not np.array_equal(velocities, atoms.arrays["velo"]):
        fail("get_velocities() differs from the velo column")
    if not velocities.any():
        fail("all velocities are zero")

    radii = np.asarray(atoms.arrays["radius"], dtype=float)
    i, j = neighbor_list("ij", atoms, radii)
    pairs = {(a, b) for a, b in zip(i.tolist(), j.tolist()) if a < b}
    if len(i) != 2 * len(pairs):
        fail("neighbor_list is not symmetric")
    nl = NeighborList(radii, skin=0.0, self_interaction=False, bothways=True)
    nl.update(atoms)
    pairs_nl = set()
    for a in range(n):
        for b in nl.get_neighbors(a)[0].tolist():
            if a < b:
                pairs_nl.add((a, b))
    if pairs_nl != pairs:
        fail(f"neighbor_list finds {len(pairs)} contacts, NeighborList {len(pairs_nl)}")

    print("ase", ase.__version__)
    print("n", n)
    print("cell", *(repr(float(x)) for x in cell.reshape(9)))
    for v in velocities:
        print("velocity", *(repr(float(x)) for x in v))
    ids = atoms.arrays["id"].tolist() if "id" in atoms.arrays else list(range(n))
    for a, b in sorted(tuple(sorted((ids[a], ids[b]))) for a, b in pairs):
        print("pair", a, b)
    print("contacts", len(pairs))
    print("z", repr(2.0 * len(pairs) / n))


if __name__ == "__main__":
    main()
