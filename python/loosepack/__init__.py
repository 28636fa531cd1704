"""loosepack: jammed packings of frictional soft spheres (3D) and discs (2D).

The functions are those of the command line, over numpy:

    State              a packing (positions, diameters, box, mu, kn, kt, springs)
    State.read(path)   any state file loosepack reads (.json, .data/.lmp, .xyz/.extxyz)
    random_state(...)  the random start (`loosepack random`)
    relax(state, ...)  relax at fixed box (`loosepack minimise`): (state, report)
    decompress(...)    the jamming point (`loosepack decompress`): (summary, trace)
    analyse(state)     rigidity and isostaticity (`loosepack analyse --json`)
    set_threads(n)     threads of later calls (`--threads`; default every core)

Bad input raises ValueError and a failed run RuntimeError, with the CLI's messages. Long
calls release the GIL and stop on Ctrl-C.
"""
from ._loosepack import (State, analyse, decompress, random_state, relax, set_threads, threads,
                         __version__, commit)

__all__ = ["State", "analyse", "decompress", "random_state", "relax", "set_threads", "threads",
           "__version__", "commit"]
