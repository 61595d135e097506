"""Does more data lift seed 000's accuracy? A learning curve for the linear SVMs of a model.

Usage:
    afford collect traversability --episodes 12000 --seed 0 --out results/big   # about 90 s here
    python tools/seed000_learning_curve.py --dataset results/big --model results/traversability \
        [--train 2000 5000 11000]

Same seed, so the dataset's episodes 0-2999 are those of ``afford reproduce traversability``.
Each action's SVM (standardised, linear, C = 1, as in the protocol) is refitted on the model's
selected features of the first ``n`` training episodes, episodes 0-1999 and then 3000 onwards,
and scored on the protocol's test episodes 2000-2999, which no fit sees. The selection (ReliefF
on episodes 0-999) is the model's and is not redone.
"""

from __future__ import annotations

import argparse

import numpy as np


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--dataset", required=True, help="a dataset of more than 3,000 episodes, same seed as the model")
    parser.add_argument("--model", required=True, help="output directory of `afford reproduce traversability`")
    parser.add_argument("--train", type=int, nargs="+", default=[2000, 5000, 11000], help="training set sizes")
    args = parser.parse_args()

    import afford
    from afford.learn import load
    from afford.sim import ACTIONS
    from sklearn.pipeline import make_pipeline
    from sklearn.preprocessing import StandardScaler
    from sklearn.svm import SVC

    data = afford.data.open(args.dataset)
    model = load(args.model)
    ids = np.asarray(data.episode_ids)
    test = np.flatnonzero((ids >= 2000) & (ids < 3000))
    # Training order: the protocol's 2,000 episodes first, then the extra ones.
    by_id = np.argsort(ids, kind="stable")
    order = np.concatenate([by_id[ids[by_id] < 2000], by_id[ids[by_id] >= 3000]])
    sizes = [n for n in args.train if n <= order.size]
    if test.size != 1000 or not sizes:
        raise SystemExit(f"need episodes 0-2999 and at least {min(args.train)} training episodes; {args.dataset} has {ids.size}")
    labels = np.asarray(data.labels)
    print("| action | features | " + " | ".join(f"{n} train" for n in sizes) + " |")
    print("|---|---|" + "---|" * len(sizes))
    for a, name in enumerate(ACTIONS):
        m = model[name]
        if m.constant is not None:
            continue
        x = np.asarray(data.features[:, m.selected])
        row = []
        for n in sizes:
            rows = order[:n]
            svm = make_pipeline(StandardScaler(), SVC(kernel="linear", C=1.0)).fit(x[rows], labels[rows, a])
            row.append(float(np.mean(svm.predict(x[test]) == labels[test, a])))
        print(f"| {name} | {m.selected.size} | " + " | ".join(f"{100 * v:.1f} %" for v in row) + " |", flush=True)


if __name__ == "__main__":
    main()
