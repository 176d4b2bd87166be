#!/bin/sh
# Progress of `awquad paper` on stderr (README, "Progress"): shown on a terminal, erased at the
# end; never when stderr is a file or a pipe, never with -q; the outputs are the same either way.
# The terminal is a pseudo-terminal from util-linux `script`; skipped (77) without it.
# usage: progress_tty.sh AWQUAD_BIN WORK_DIR
set -eu
bin=$1
work=$2
command -v script > /dev/null 2>&1 || { echo "util-linux script is missing: skipped"; exit 77; }
rm -rf "$work"
mkdir -p "$work"
args="paper --no-figures --no-trace --set simulation.duration=700"
fail() { echo "FAIL: $1"; exit 1; }

# stderr on a pseudo-terminal (script's output is what the terminal shows).
script -qec "'$bin' $args --out '$work/tty' 2>&1 >/dev/null" /dev/null < /dev/null > "$work/tty.txt"
grep -q "awquad: [0-9]*/[0-9]* control steps (" "$work/tty.txt" || { cat "$work/tty.txt"; fail "no progress line on a terminal"; }
grep -q "ETA" "$work/tty.txt" || fail "no ETA in the progress line"
# Erased at the end: the last thing written is carriage return + erase-line.
[ "$(tail -c 4 "$work/tty.txt" | od -An -tx1 | tr -d ' \n')" = "0d1b5b4b" ] || { tail -c 40 "$work/tty.txt" | od -c; fail "the progress line is not erased at the end"; }

# stderr into a file, and into a pipe: no progress.
"$bin" $args --out "$work/file" > /dev/null 2> "$work/file.txt"
grep -q "control steps" "$work/file.txt" && fail "progress written into a file"
"$bin" $args --out "$work/pipe" 2>&1 > /dev/null | cat > "$work/pipe.txt"
grep -q "control steps" "$work/pipe.txt" && fail "progress written into a pipe"
# -q on a terminal: none.
script -qec "'$bin' $args -q --out '$work/quiet' 2>&1" /dev/null < /dev/null > "$work/quiet.txt"
grep -q "control steps" "$work/quiet.txt" && fail "progress shown with -q"

# The outputs do not depend on where stderr goes.
diff -r "$work/tty" "$work/file" || fail "outputs differ with progress shown"
diff -r "$work/tty" "$work/quiet" || fail "outputs differ with -q"
echo "progress: $(tr '\r' '\n' < "$work/tty.txt" | grep -c 'control steps') redraws on the terminal, none elsewhere"
rm -rf "$work"
