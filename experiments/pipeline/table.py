#!/usr/bin/env python3
"""Prints the issue-10 table from the eval JSONs of run_table.sh: success,
collision and timeout rates with Wilson 95% intervals on success."""
import json, math, os, sys

def wilson(k, n, z=1.959963984540054):
    if n == 0:
        return (float('nan'), float('nan'))
    p = k / n
    d = 1 + z * z / n
    c = (p + z * z / (2 * n)) / d
    h = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / d
    return (c - h, c + h)

out = sys.argv[1]
rows = ['paper_handmade', 'handmade_memory', 'handmade_map', 'handmade_online']
cols = ['rooms', 'dynamic', 'corridors', 'barn', 'playground', 'maze']
print('| controller | ' + ' | '.join(cols) + ' |')
print('|---' * (len(cols) + 1) + '|')
for r in rows:
    cells = []
    for c in cols:
        p = os.path.join(out, '%s__%s.json' % (r, c))
        if not os.path.exists(p):
            cells.append('– (refused)' if os.path.exists(p[:-5] + '.err') else '–')
            continue
        eps = json.load(open(p))['episodes']
        # Rows run with larger sets are cut to the common size: scenario i of
        # a generator or sampler does not depend on the count.
        n = min(len(json.load(open(q))['episodes']) for q in
                [os.path.join(out, '%s__%s.json' % (rr, c)) for rr in rows]
                if os.path.exists(q))
        eps = eps[:n]
        k = sum(e['outcome'] == 'success' for e in eps)
        col = sum(e['outcome'] == 'collision' for e in eps)
        lo, hi = wilson(k, n)
        cells.append('%.1f%% [%.1f, %.1f] / %.1f%% coll. (n=%d)' % (100 * k / n, 100 * lo, 100 * hi, 100 * col / n, n))
    print('| %s | %s |' % (r, ' | '.join(cells)))
