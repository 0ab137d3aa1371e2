#!/usr/bin/env python3
"""Scores a tips CSV (lapar track --tips, or render --lesson's OUT_tips.csv) against a
`lapar synth --truth` CSV: how many true tips were reported, and the error of those reported
(median, p90, share of true tips within 10 / 20 px). Tool ids must be left / right, as synth
names its hands.

    bench/score_tips.py TRUTH.csv TIPS.csv [--json OUT.json]
"""
import csv
import json
import math
import sys


def truths(path):
    out = {}
    for row in csv.DictReader(open(path)):
        for tool in ('left', 'right'):
            if row[tool + '_visible'] == '1':
                out[(int(row['frame']), tool)] = (float(row[tool + '_x_px']), float(row[tool + '_y_px']))
    return out


def main(truth_csv, tips_csv, json_path=None):
    truth = truths(truth_csv)
    errors, reported, unmatched = [], 0, 0
    for row in csv.DictReader(open(tips_csv)):
        if row['state'] == 'out_of_view' or not row['x_px']:
            continue
        reported += 1
        key = (int(row['frame']), row['tool'])
        if key not in truth:
            unmatched += 1
            continue
        x, y = truth[key]
        errors.append(math.hypot(float(row['x_px']) - x, float(row['y_px']) - y))
    if not errors:
        sys.exit(f'{tips_csv}: no reported tip matches a true tip of {truth_csv}')
    errors.sort()
    at = lambda q: errors[min(len(errors) - 1, int(q * len(errors)))]
    within = lambda px: sum(e <= px for e in errors) / len(truth)
    print(f'true tips {len(truth)}, reported {reported} ({unmatched} where none is), '
          f'median {at(0.5):.2f} px, p90 {at(0.9):.2f} px, '
          f'within 10 px {within(10):.3f}, within 20 px {within(20):.3f}')
    if json_path:
        with open(json_path, 'w') as out:
            json.dump({'lesson_tips': {'true_tips': len(truth), 'reported': reported,
                                       'unmatched': unmatched, 'median_px': at(0.5),
                                       'p90_px': at(0.9), 'within_10px': within(10),
                                       'within_20px': within(20)}}, out)


if __name__ == '__main__':
    if len(sys.argv) == 5 and sys.argv[3] == '--json':
        main(sys.argv[1], sys.argv[2], sys.argv[4])
    elif len(sys.argv) == 3:
        main(sys.argv[1], sys.argv[2])
    else:
        sys.exit(__doc__)
