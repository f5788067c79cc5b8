"""NSGA-II (pymoo) over the five K&C and ride criteria r1..r5, with silentblock as the evaluator.

The optimizer's variables are the normalized logarithmic stiffnesses u in [0, 1]^5, mapped to
k = 0.14 * 100**u kN/mm (the design box 0.14..14 kN/mm). One `silentblock evaluate` process
serves the whole run: each generation goes to it as one JSON line (one batch on the GPU, or on
every CPU core), and its answer line holds one result row per design, in order.

    pip install pymoo
    python examples/pymoo_nsga2.py --pop 40 --gen 30

A design whose bump event diverged (or whose K&C solve failed) has null criteria; it is made
infeasible, so it never enters the front.
"""

import argparse
import json
import subprocess

import numpy as np
from pymoo.algorithms.moo.nsga2 import NSGA2
from pymoo.core.problem import Problem
from pymoo.optimize import minimize

K_LO, K_HI = 0.14, 14.0  # kN/mm, the default scenario's design box
CRITERIA = ["r1", "r2", "r3", "r4", "r5"]


class Silentblock:
    """A running `silentblock evaluate`: one request line, one answer line."""

    def __init__(self, binary, backend, scenario=None):
        cmd = [binary, "evaluate", "--backend", backend]
        if scenario:
            cmd += ["--scenario", scenario]
        # stderr is inherited: silentblock says there which backend runs.
        self.proc = subprocess.Popen(
            cmd, stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True, bufsize=1
        )

    def evaluate(self, k):
        """Result rows for the designs k (n x 5, kN/mm)."""
        self.proc.stdin.write(json.dumps(np.asarray(k).tolist()) + "\n")
        self.proc.stdin.flush()
        line = self.proc.stdout.readline()
        if not line:
            raise RuntimeError(f"silentblock exited with code {self.proc.wait()}")
        answer = json.loads(line)
        if isinstance(answer, dict):
            raise ValueError(answer["error"])
        return answer

    def close(self):
        self.proc.stdin.close()
        self.proc.wait()


def criteria(row):
    """[r1, r2, r3, r4, r5] of a result row; None where any is missing (diverged, failed)."""
    r = [row["criteria"][c]["residual"] if c != "r4" else row.get("r4") for c in CRITERIA]
    return None if any(x is None for x in r) else r


class BushingProblem(Problem):
    def __init__(self, evaluator):
        super().__init__(n_var=5, n_obj=5, n_ieq_constr=1, xl=0.0, xu=1.0)
        self.evaluator = evaluator

    def _evaluate(self, u, out, *args, **kwargs):
        rows = self.evaluator.evaluate(K_LO * (K_HI / K_LO) ** u)
        r = [criteria(row) for row in rows]
        # Infeasible (G > 0) when the criteria are missing; its F is a placeholder that the
        # constrained domination of NSGA-II never compares with a feasible design.
        out["F"] = np.array([x if x is not None else [1e9] * 5 for x in r])
        out["G"] = np.array([[-1.0] if x is not None else [1.0] for x in r])


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--pop", type=int, default=40, help="population size")
    p.add_argument("--gen", type=int, default=30, help="generations")
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--backend", default="auto", choices=["auto", "gpu", "cpu"])
    p.add_argument("--scenario", help="scenario file (TOML); its design box must be 0.14..14 kN/mm")
    p.add_argument("--bin", default="silentblock", help="the silentblock executable")
    a = p.parse_args()

    evaluator = Silentblock(a.bin, a.backend, a.scenario)
    try:
        res = minimize(
            BushingProblem(evaluator),
            NSGA2(pop_size=a.pop),
            ("n_gen", a.gen),
            seed=a.seed,
            verbose=False,
        )
    finally:
        evaluator.close()

    if res.X is None:
        print("no feasible design found")
        return
    X, F = np.atleast_2d(res.X), np.atleast_2d(res.F)
    print(f"{len(X)} non-dominated designs after {a.gen} generations of {a.pop}:")
    head = "".join(f"{f'k{i} kN/mm':>10}" for i in range(1, 6))
    head += "".join(f"{c:>11}" for c in CRITERIA)
    print(head)
    for u, f in sorted(zip(X, F), key=lambda uf: uf[1][3]):
        k = K_LO * (K_HI / K_LO) ** u
        print("".join(f"{x:10.3f}" for x in k) + "".join(f"{x:11.4g}" for x in f))


if __name__ == "__main__":
    main()
