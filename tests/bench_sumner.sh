#!/usr/bin/env bash
# Real meshes, when they are at hand: the Sumner pose sets (horse, cat, lion;
# same connectivity, so the ground truth is the identity) through a real mscd,
# scored by the independent evaluator beside them, for the default and for
# --variant paper. Prints the tables; asserts nothing. Skipped, saying why,
# when ../shared/data/sumner or the evaluator (python3-scipy) is missing.
set -u
cd "$(dirname "$0")/.."
eval_dir=../shared/eval
if [ ! -d ../shared/data/sumner ] || [ ! -x "$eval_dir/sumner.sh" ]; then
    echo "bench_sumner: skipped (no ../shared/data/sumner or ../shared/eval/sumner.sh here)"
    exit 0
fi
if ! /usr/bin/python3 -c 'import scipy' 2>/dev/null && ! python3 -c 'import scipy' 2>/dev/null; then
    echo "bench_sumner: skipped (the evaluator needs scipy: apt-get install python3-scipy)"
    exit 0
fi
for opts in "" "--variant paper" "--method dp" "--samples 100" "--samples 200"; do
    echo "Sumner sets, msc-client submit ${opts:-(defaults)}:"
    # shellcheck disable=SC2086
    "$eval_dir/sumner.sh" $opts
    echo
done
