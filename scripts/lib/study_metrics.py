"""Shared by the study reports: the headline numbers of one `actseq eval` folder, and their formatting."""
import json
import math
import statistics

KEYS = ['mAP', 'AP c', 'AP tl', 'AP tr', 'AP ll', 'AP lr', 'top-1', 'maneuver top-1', 'mean ECE']


def headline(folder):
    """mAP, per-class AP, top-1 (all, and on samples whose truth is not plain cruise) in %, mean ECE, the
    bootstrap interval of mAP by vehicle if eval wrote one."""
    m = json.load(open(f'{folder}/metrics.json'))
    maneuver = [v for k, v in m['per_sequence'].items() if k != 'c']
    count = sum(v['count'] for v in maneuver)
    out = {'samples': m['samples'], 'mAP': 100 * m['mean_ap'], 'top-1': 100 * m['top1'],
           'maneuver top-1': 100 * sum(v['count'] * v['top1'] for v in maneuver) / count if count else math.nan,
           'mean ECE': m['mean_ece'], 'ci': m.get('bootstrap', {}).get('mean_ap')}
    for action in ('c', 'tl', 'tr', 'll', 'lr'):
        out[f'AP {action}'] = 100 * m['ap'][action]
    return out


def number(key, value):
    return f'{value:.3f}' if key == 'mean ECE' else f'{value:.1f}'


def spread(key, values):
    """mean ± sd over seeds (just the value for one seed)."""
    if len(values) == 1:
        return number(key, values[0])
    return f'{number(key, statistics.mean(values))} ± {number(key, statistics.stdev(values))}'


def interval(m):
    """The 95 % interval of mAP by vehicle, or '-'."""
    return f'{100 * m["ci"][0]:.1f}-{100 * m["ci"][1]:.1f}' if m['ci'] else '-'
