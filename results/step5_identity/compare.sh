#!/usr/bin/env bash
# Compares a new reference folder with the baseline: reports, confusion files, failure pictures, content hashes.
A=${BASE:-/work/ref/base}; N=$1
for f in report.json report.md; do cmp $A/check/$f $N/check/$f && echo "same check/$f"; done
for f in $(cd $A/check && ls *.csv *.png 2>/dev/null); do cmp -s $A/check/$f $N/check/$f && echo "same check/$f" || echo "DIFF check/$f"; done
diff -r -q $A/check/failures $N/check/failures && echo "same check/failures/ ($(find $A/check/failures -type f | wc -l) files)"
for s in ds_sumo ds_av; do diff <(grep -i hash $A/$s.stats) <(grep -i hash $N/$s.stats) && echo "same $s hash: $(grep -i hash $A/$s.stats | head -1)"; done
diff $A/ds_sumo.stats $N/ds_sumo.stats > /dev/null && echo "same ds_sumo stats output"; diff $A/ds_av.stats $N/ds_av.stats >/dev/null && echo "same ds_av stats output"
