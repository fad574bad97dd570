"""Phase recovery on the box lift: the STARHMM's phases from the demonstrations (issue 11).

Paper: *Towards Learning Hierarchical Skills for Multi-Phase Manipulation Tasks*, Section IV-A:
"Given only two demonstrations of bimanual grasping, the robot successfully decomposed the task
into five phases" (Fig. 3), with kappa chosen by the clustering "with the highest intra-cluster
and lowest inter-cluster similarities" (Section II-C).

A STARHMM (``baselines.box_model.fit_box_model``: the paper's state, features and finger PCA)
is fitted on ``n`` right-first and ``n`` left-first demonstrations of ``BoxLift-v0``
(``n`` = 1, the paper's two demonstrations; 5 and 10 as robustness rows), once with kappa chosen
by the model's criterion (the paper's similarity criterion; BIC as the option, for ``n`` <= 5),
once with kappa = 5 given, each with the initial clustering's two similarities
(``fit_box_model(kernel=...)``): the paper's contact distribution kernel (the default) and an
RBF kernel on the standardised contact features (this package's earlier reading). The
Viterbi phases of the demonstrations are matched one-to-one to
the env's contact phases ``info["phase"]`` (Hungarian, ``scipy.optimize.linear_sum_assignment``)
and the frame accuracy is the share of transitions whose matched phase is the true one.

Writes into ``--out`` (default ``results/boxlift_phases/``): ``phases.csv`` (one row per fit),
``summary.md`` (the table beside the paper's), ``phases.png`` (true and recovered phases of the
two demonstrations) and ``meta.json``.

Usage: ``python -m baselines.experiments.boxlift_phases [--quiet]`` (about 3 min on a loaded
core).
"""

from __future__ import annotations

import argparse
import os
import time
import warnings
from typing import Any

import numpy as np
import pandas as pd

import lfd_gym  # noqa: F401 - registers the ids
from baselines.box_model import fit_box_model, match_phases
from baselines.results import atomic_write_text, write_meta
from lfd_gym.demos import collect
from lfd_gym.envs.box_lift import phases_of
from lfd_gym.progress import progress

ENV_ID = "lfd_gym/BoxLift-v0"
#: Seeds of ``collect`` for the right-first and the left-first demonstrations.
DEMO_SEEDS = {"right-first": 0, "left-first": 1}


def demonstrations(n: int, hold_time: float, quiet: bool = True) -> dict[str, list[Any]]:
    """``n`` demonstrations of each kind (``collect`` seeds ``DEMO_SEEDS``), hold ``hold_time``."""
    return {
        demo: list(collect(ENV_ID, n, seed, supported=True, demonstration=demo,
                           hold_time=hold_time, show_progress=not quiet))
        for demo, seed in DEMO_SEEDS.items()
    }  # fmt: skip


def recover(
    demos: list[Any],
    n_phases: int | None,
    criterion: str,
    seed: int = 0,
    kernel: str = "contact",
) -> dict[str, Any]:
    """Fit on ``demos`` and score the Viterbi phases against ``info["phase"]``.

    Returns
    -------
    dict
        ``n_phases`` chosen, ``accuracy``, ``mapping`` (model -> true phase), ``fit_s``,
        ``criterion_scores``, ``warnings`` (EM convergence warnings), ``predicted`` and
        ``truth`` (per demonstration, the true phases as 1-5, the predicted matched to them,
        0 where unmatched).
    """
    obs = [d.observations for d in demos]
    acts = [d.actions for d in demos]
    t0 = time.perf_counter()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        model, feats = fit_box_model(
            obs, acts, n_phases=n_phases, criterion=criterion, seed=seed, kernel=kernel
        )
    fit_s = time.perf_counter() - t0
    pred = model.predict([feats.state(o) for o in obs], acts)
    truth = [phases_of(o)[1:] for o in obs]  # the phase after each transition's step
    mapping, acc = match_phases(np.concatenate(pred), np.concatenate(truth))
    return {
        "n_phases": model.n_phases_,
        "accuracy": acc,
        "mapping": mapping,
        "fit_s": fit_s,
        "criterion_scores": dict(model.criterion_scores_),
        "warnings": [str(w.message) for w in caught if "STARHMM" in str(w.message)],
        "predicted": [np.array([mapping.get(int(k), 0) for k in p]) for p in pred],
        "truth": truth,
    }


def _plot(path: str, result: dict[str, Any], dt: float) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 1, figsize=(8, 4.5), sharex=True)
    for ax, name, truth, pred in zip(
        axes, DEMO_SEEDS, result["truth"], result["predicted"], strict=True
    ):
        t = np.arange(len(truth)) * dt
        ax.step(t, truth, where="post", lw=3, alpha=0.4, label="info['phase']")
        ax.step(t, pred, where="post", lw=1.2, color="k", label="STARHMM (matched)")
        ax.set_yticks([1, 2, 3, 4, 5])
        ax.set_ylabel(f"{name}\nphase")
    axes[0].legend(loc="upper left", fontsize=8)
    axes[0].set_title(
        f"two demonstrations, kappa chosen = {result['n_phases']} (contact kernel): "
        f"frame accuracy {100 * result['accuracy']:.1f} %"
    )
    axes[1].set_xlabel("time (s)")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def _summary(df: pd.DataFrame, hold_time: float) -> str:
    two = df[df.demos_each == 1]
    chosen = two[(two.kappa == "criterion: similarity") & (two.kernel == "contact")].iloc[0]
    given = two[(two.kappa == "given: 5") & (two.kernel == "contact")].iloc[0]
    rbf = two[(two.kappa == "criterion: similarity") & (two.kernel == "rbf")].iloc[0]
    lines = [
        "# BoxLift-v0: phase recovery (issue 11, the paper's Section IV-A, Fig. 3)",
        "",
        f"Demonstrations: the kinesthetic teacher (hold {hold_time:g} s after the lift); "
        "accuracy = transitions whose Viterbi phase, matched one-to-one to the contact phases "
        "(Hungarian), is `info['phase']`.",
        "",
        "| demonstrations | kappa | clustering kernel | phases | frame accuracy | EM fit (s) "
        "| paper |",
        "|---|---|---|---|---|---|---|",
    ]
    for _, r in df.iterrows():
        paper = "5 phases (two demonstrations)" if r.demos_each == 1 else ""
        lines.append(
            f"| {r.demos_each} + {r.demos_each} | {r.kappa} | {r.kernel} | {r.n_phases} | "
            f"{100 * r.accuracy:.1f} % | {r.fit_s:.1f} | {paper} |"
        )
    if chosen.n_phases == 5 and chosen.accuracy >= 0.9:
        met = "met"
    elif given.accuracy >= 0.9:
        met = "met only with kappa = 5 given"
    else:
        met = "not met"
    verdict = (
        "picks 5, as the paper"
        if chosen.n_phases == 5
        else f"does NOT pick 5: it picks {chosen.n_phases}"
    )
    lines += [
        "",
        f"- The paper's similarity criterion with its contact distribution kernel on the two "
        f"demonstrations {verdict} (frame accuracy {100 * chosen.accuracy:.1f} %); with kappa = "
        f"5 given the accuracy is {100 * given.accuracy:.1f} % (issue 11 requires 5 phases and "
        f">= 90 %: {met}).",
        f"- Similarity scores per kappa (two demonstrations, contact kernel): "
        f"{chosen.criterion_scores}.",
        f"- With an RBF kernel on the standardised contact features instead, the same criterion "
        f"picks {rbf.n_phases} (frame accuracy {100 * rbf.accuracy:.1f} %; scores "
        f"{rbf.criterion_scores}): a smooth kernel makes phases that differ in one contact "
        "(3 and 4: the table) similar, so merging them costs the criterion little.",
        "- The contact kernel (`reward_shaping.starhmm.contact_affinity`) is the paper's "
        "contact distribution kernel in the form the features allow: per pair of objects "
        "(right hand-box, left hand-box, box-table) a normalised set kernel on the parts in "
        "contact (fingers, palm, table within 1 cm), multiplied; the paper computed it on "
        "object point clouds.",
    ]
    return "\n".join(lines) + "\n"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="results/boxlift_phases")
    parser.add_argument("--hold-time", type=float, default=3.0,
                        help="s the teacher holds the box up (the env's hold_time)")  # fmt: skip
    parser.add_argument("--sizes", type=int, nargs="+", default=[1, 5, 10],
                        help="demonstrations of each kind per fit")  # fmt: skip
    parser.add_argument("--bic-max", type=int, default=5,
                        help="BIC rows only up to this size (BIC fits every kappa)")  # fmt: skip
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    args = parser.parse_args()
    t0 = time.perf_counter()
    os.makedirs(args.out, exist_ok=True)
    all_demos = demonstrations(max(args.sizes), args.hold_time, quiet=args.quiet)
    jobs = [(n, k, c, kern) for n in args.sizes
            for k, c, kern in ((None, "similarity", "contact"), (None, "similarity", "rbf"),
                               (None, "bic", "contact"), (5, "similarity", "contact"),
                               (5, "similarity", "rbf"))
            if not (c == "bic" and n > args.bic_max)]  # fmt: skip
    rows, plot_result = [], None
    for n, k, crit, kern in progress(jobs, desc="STARHMM fits", unit="fit", quiet=args.quiet):
        demos = all_demos["right-first"][:n] + all_demos["left-first"][:n]
        r = recover(demos, k, crit, seed=args.seed, kernel=kern)
        if n == 1 and k is None and crit == "similarity" and kern == "contact":
            plot_result = r
        rows.append({
            "demos_each": n, "kappa": f"criterion: {crit}" if k is None else f"given: {k}",
            "kernel": kern,
            "n_phases": r["n_phases"], "accuracy": r["accuracy"], "fit_s": r["fit_s"],
            "mapping": " ".join(f"{a}->{b}" for a, b in sorted(r["mapping"].items())),
            "criterion_scores": {int(a): round(float(b), 3)
                                 for a, b in r["criterion_scores"].items()},
            "em_warnings": len(r["warnings"]),
        })  # fmt: skip
    df = pd.DataFrame(rows)
    atomic_write_text(os.path.join(args.out, "phases.csv"), df.to_csv(index=False))
    if plot_result is not None:
        _plot(os.path.join(args.out, "phases.png"), plot_result, 0.1)
    text = _summary(df, args.hold_time)
    atomic_write_text(os.path.join(args.out, "summary.md"), text)
    seeds = [args.seed, *DEMO_SEEDS.values()]
    write_meta(args.out, seeds=seeds, wall_time_s=time.perf_counter() - t0,
               extra={"env_id": ENV_ID, **vars(args)})  # fmt: skip
    print(text)


if __name__ == "__main__":
    main()
