"""Paired pilot numbers of results/closed_loop/decisions/README.md: per run folder RUNS/<seed>/<arm>/ (ego.json,
ego_series.csv), the ego.json metrics plus candidate cut-in metrics from the speed series, each arm minus the first,
with sign-flip p values (20,000 draws, seed 1).  Usage: pilot_metrics.py RUNS default,yield 101-140"""
# candidate cut-in metrics from ego_series.csv + ego.json cut_ins; paired vs default
import json, csv, sys, os, random, math
root = sys.argv[1]; arms = sys.argv[2].split(','); seeds = [int(x) for x in sys.argv[3].split('-')]
seeds = range(seeds[0], seeds[1] + 1)
def load(d):
    j = json.load(open(d + '/ego.json'))
    t = []; v = []
    for r in csv.DictReader(open(d + '/ego_series.csv')):
        t.append(float(r['T_S'])); v.append(float(r['SPEED_MPS']))
    acc = {}
    for k in range(1, len(t)):
        if t[k] - t[k-1] < 0.15: acc[round(t[k],1)] = (v[k] - v[k-1]) / (t[k] - t[k-1])
    cuts = [c['t_s'] for c in j['cut_ins']]
    # 0.5 s window decel
    tv = dict(zip([round(x,1) for x in t], v))
    acc5 = {}
    for tt in tv:
        b = round(tt - 0.5, 1)
        if b in tv: acc5[tt] = (tv[tt] - tv[b]) / 0.5
    def wd5(c): return max([0.0] + [-a for tt, a in acc5.items() if c - 1.0 - 1e-9 <= tt <= c + 3.0 + 1e-9])
    hb5 = 0; br = False
    for tt in sorted(acc5):
        h = acc5[tt] < -2.0
        if h and not br: hb5 += 1
        br = h
    gaps = {}
    for r in csv.DictReader(open(d + '/ego_series.csv')):
        if r['LEADER_GAP_M'] and float(r['SPEED_MPS']) >= 2: gaps[round(float(r['T_S']),1)] = float(r['LEADER_GAP_M']) / float(r['SPEED_MPS'])
    below = 0.0
    for tt, g in gaps.items():
        if g < 1.0 and any(c - 1e-9 <= tt <= c + 3 + 1e-9 for c in cuts): below += 0.1
    m = dict(j['metrics'])
    # strongest decel within [t-1, t+3] of any cut-in
    def window_decel(c):
        return max([0.0] + [-a for tt, a in acc.items() if c - 1.0 - 1e-9 <= tt <= c + 3.0 + 1e-9])
    wd = [window_decel(c) for c in cuts]
    m['max_decel_at_cut_ins'] = max(wd) if wd else 0.0
    m['sum_decel_at_cut_ins'] = sum(wd)
    m['sum_excess_decel_at_cut_ins'] = sum(max(0, x - 1.5) for x in wd)
    m['mtg_after'] = m['min_time_gap_after_cut_in_s']
    m['max_decel5_at_cut_ins'] = max([wd5(c) for c in cuts] + [0.0])
    m['sum_decel5_at_cut_ins'] = sum(wd5(c) for c in cuts)
    m['decel5_events_2'] = hb5
    m['below1s_after_cut_in'] = below
    m['neg_mtg_after_capped'] = -(min(m['min_time_gap_after_cut_in_s'], 2.0) if m['min_time_gap_after_cut_in_s'] is not None else 2.0)
    return m
keys = ['max_decel5_at_cut_ins','sum_decel5_at_cut_ins','decel5_events_2','below1s_after_cut_in','hard_braking_events','hard_braking_at_cut_ins','max_decel_at_cut_ins','sum_decel_at_cut_ins','sum_excess_decel_at_cut_ins','neg_mtg_after_capped','strongest_deceleration_mps2','time_below_ttc_s','time_below_1s_gap_s','cut_ins','interventions','unnecessary_interventions','travel_time_s','time_uncomfortable_s']
data = {}
for s in seeds:
    for a in arms:
        d = f'{root}/{s}/{a}'
        if os.path.exists(d + '/ego.json'): data[(s, a)] = load(d)
def signflip(diffs, n=20000):
    rng = random.Random(1); obs = abs(sum(diffs)); c = 0
    for _ in range(n):
        if abs(sum(x if rng.random() < .5 else -x for x in diffs)) >= obs - 1e-12: c += 1
    return c / n
base = arms[0]
for a in arms[1:]:
    pairs = [s for s in seeds if (s, base) in data and (s, a) in data]
    print(f'== {a} - {base}: {len(pairs)} runs')
    for k in keys:
        dd = [(data[(s,a)][k], data[(s,base)][k]) for s in pairs if data[(s,a)][k] is not None and data[(s,base)][k] is not None]
        if not dd: continue
        diffs = [x - y for x, y in dd]
        mb = sum(y for _, y in dd)/len(dd); ma = sum(x for x, _ in dd)/len(dd)
        print(f'  {k:30s} {mb:8.3f} {ma:8.3f} diff {ma-mb:+8.3f}  nz {sum(1 for x in diffs if abs(x)>1e-9):3d} p {signflip(diffs):.4f}')
