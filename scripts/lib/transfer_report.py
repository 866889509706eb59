#!/usr/bin/python3
"""The leave-one-family-out report (issue #20 part 2) from the evaluation folders of scripts/study_transfer.sh, for
the seeds given: usable while the study still trains later seeds (a partial report over the seeds done).

    scripts/lib/transfer_report.py EVALS HEURISTIC_DIR OUT.md --seeds "1" [--families "..."] [--note TEXT]

EVALS holds the evaluations (the study's WORK/eval: <model>-on-<family>, <model>-plain-on-<family>), HEURISTIC_DIR
holds map-heuristic-on-<family> (`actseq eval --baseline map --maps generated_<family>-`); only their metrics.json
is read, so a folder of copied metrics.json files (results/transfer_study/seed1) serves as both. Targets: held-out mAP within 5
points of in-distribution, AP ll / lr within 15 %, maneuver top-1 above the map heuristic's, mean ECE <= 0.02."""
import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from study_metrics import headline, interval, spread  # noqa: E402

KEYS = ['mAP', 'AP ll', 'AP lr', 'top-1', 'maneuver top-1', 'mean ECE']
FAMILIES = 'priority_junction signal_junction merge_road junction_row junction_loop'


def verdicts(held, ind, heuristic):
    """The issue's four targets on one family, from the seed means."""
    mean = lambda rows, k: sum(r[k] for r in rows) / len(rows)  # noqa: E731
    out = {'mAP within 5 points': mean(ind, 'mAP') - mean(held, 'mAP') <= 5.0}
    for k in ('AP ll', 'AP lr'):
        out[f'{k} within 15 %'] = mean(held, k) >= 0.85 * mean(ind, k)
    out['maneuver top-1 above the map heuristic'] = mean(held, 'maneuver top-1') > heuristic['maneuver top-1']
    out['mean ECE <= 0.02'] = mean(held, 'mean ECE') <= 0.02
    return out


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('evals')
    parser.add_argument('heuristic_dir')
    parser.add_argument('out')
    parser.add_argument('--seeds', required=True)
    parser.add_argument('--families', default=FAMILIES)
    parser.add_argument('--note', default='')
    args = parser.parse_args()
    seeds, families = args.seeds.split(), args.families.split()
    lines = ['# Leave-one-family-out on generated layouts (issue #20 part 2)', '']
    if args.note:
        lines += [args.note, '']
    lines += [f'Seeds {" ".join(seeds)} (mean ± sd over seeds when more than one). Calibrated predictions (the '
              'calibration each training fitted on its own validation split); "plain": the same models without it.',
              '', '| held-out family | model | test samples | ' + ' | '.join(KEYS) + ' | mAP plain | mean ECE plain | '
              f'mAP 95 % CI by vehicle (seed {seeds[0]}) |', '|:--|:--|--:|' + '--:|' * (len(KEYS) + 3)]
    targets = {}
    for f in families:
        rows = {'trained on all families': 'all-seed-{}', 'trained without it': f'without-{f}-seed-{{}}'}
        ms = {}
        for label, name in rows.items():
            ms[label] = [headline(f'{args.evals}/{name.format(s)}-on-{f}') for s in seeds]
            plain = [headline(f'{args.evals}/{name.format(s)}-plain-on-{f}') for s in seeds]
            lines.append(f'| {f} | {label} | {ms[label][0]["samples"]} | '
                         + ' | '.join(spread(k, [m[k] for m in ms[label]]) for k in KEYS)
                         + f' | {spread("mAP", [m["mAP"] for m in plain])} | '
                         f'{spread("mean ECE", [m["mean ECE"] for m in plain])} | {interval(ms[label][0])} |')
        held, ind = ms['trained without it'], ms['trained on all families']
        lines.append(f'| {f} | **held-out - in-distribution** | | '
                     + ' | '.join(spread(k, [h[k] - i[k] for h, i in zip(held, ind)]) for k in KEYS) + ' | | | |')
        h = headline(f'{args.heuristic_dir}/map-heuristic-on-{f}')
        lines.append(f'| {f} | map heuristic | {h["samples"]} | ' + ' | '.join(spread(k, [h[k]]) for k in KEYS)
                     + f' | | | {interval(h)} |')
        targets[f] = verdicts(held, ind, h)
    names = list(next(iter(targets.values())))
    lines += ['', '## Targets on held-out layouts', '', '| held-out family | ' + ' | '.join(names) + ' |',
              '|:--|' + ':--|' * len(names)]
    for f, v in targets.items():
        lines.append(f'| {f} | ' + ' | '.join('yes' if v[n] else '**no**' for n in names) + ' |')
    Path(args.out).write_text('\n'.join(lines) + '\n')
    print('\n'.join(lines))


if __name__ == '__main__':
    main()
