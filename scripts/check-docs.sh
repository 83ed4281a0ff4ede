#!/usr/bin/env bash
# Fails (exit 1, one `file:line: text` per hit) when a tracked file speaks of numbered work
# periods or of who else used the machine: "session 5", "sessions 5-9", "session-5 plans",
# "this session", "round 2", "rounds 1-2", "shared machine", "other jobs", ... History belongs in
# CHANGELOG.md (dated) and in docs/decisions/ pages written as decisions, not in docs, comments
# or configs. A line that must use such words for another meaning (the gap workflow's greedy
# "Round 1" in a report, say) carries the marker `check-docs: allow`.
#
# It also checks two statements against the code they describe: ARCHITECTURE.md's
# default-members sentence against Cargo.toml, and `jumpctl eval --noise`'s help against
# jump-env's noise presets.
#
# Usage: scripts/check-docs.sh   (from anywhere inside the repository)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"

# Word boundaries by hand ((^|[^a-z]) ...) so the same pattern works in any grep -E.
patterns=(
    '(^|[^a-z])sessions?[ -][0-9]'                      # session 5, sessions 5-9, session-5
    '(^|[^a-z])(this|last|previous|next) session'       # this session's host, last session
    '(^|[^a-z_.])rounds? [0-9]'                         # round 2, rounds 1-2 (not round(), .round())
    'shared machine|machine shared|busy machine'
    'shared cores|cores shared|shared 2-core|2-core machine shared'
    'other jobs|other agents|shared with other'
)
regex="$(IFS='|'; echo "${patterns[*]}")"

# Tracked text files, minus the dated history, lock files and this script (it names the words).
mapfile -t files < <(git ls-files | grep -vE '(^|/)(CHANGELOG\.md|Cargo\.lock|[^/]*\.lock)$|^scripts/check-docs\.sh$')

hits="$(printf '%s\0' "${files[@]}" | xargs -0 grep -nIiE -- "$regex" 2>/dev/null |
    grep -v 'check-docs: allow' || true)"
status=0
if [ -n "$hits" ]; then
    echo "check-docs: diary markers or machine-sharing remarks in tracked files:" >&2
    echo "$hits" >&2
    echo "check-docs: state the fact without its history (history goes to CHANGELOG.md)." >&2
    status=1
fi

# Statements that must stay in step with the code they describe.
# 1. ARCHITECTURE.md names every workspace member that default-members leaves out.
members() { # the crate names listed in Cargo.toml's `$1 = [ ... ]`
    awk -v key="$1" '$1 == key && $2 == "=" { on = 1; next } on && /^\]/ { on = 0 }
        on { gsub(/[",]/, ""); sub(/.*\//, ""); if ($1 != "") print $1 }' Cargo.toml
}
line="$(grep -n 'Default members leave out' ARCHITECTURE.md | head -1 || true)"
sentence="$(grep -A3 'Default members leave out' ARCHITECTURE.md | tr '\n' ' ' | sed 's/, so .*//')"
for m in $(comm -23 <(members members | sort) <(members default-members | sort)); do
    if ! grep -q "\`$m\`" <<<"$sentence"; then
        echo "ARCHITECTURE.md:${line%%:*}: the default-members sentence does not name \`$m\`, which Cargo.toml's default-members leaves out" >&2
        status=1
    fi
done
# 2. `jumpctl eval --noise`'s help lists every jump-env noise preset.
help_line="$(grep -n 'Noise preset:' crates/cli/src/commands/eval.rs | head -1 || true)"
help="$(grep -A2 'Noise preset:' crates/cli/src/commands/eval.rs | tr '\n' ' ')"
for n in $(sed -n '/pub fn name(self)/,/^    }/p' crates/jump-env/src/noise.rs | grep -o '=> "[a-z0-9-]*"' | tr -d '=>" '); do
    if ! grep -qE "(^|[^a-z0-9-])$n([^a-z0-9-]|\$)" <<<"$help"; then
        echo "crates/cli/src/commands/eval.rs:${help_line%%:*}: --noise's help does not list the preset $n (crates/jump-env/src/noise.rs)" >&2
        status=1
    fi
done

if [ "$status" -ne 0 ]; then
    exit 1
fi
echo "check-docs: no diary markers in ${#files[@]} tracked files; the checked statements are in step"
