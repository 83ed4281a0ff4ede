#!/usr/bin/env bash
# Fails (exit 1, one `file:line: text` per hit) when a tracked file speaks of numbered work
# periods or of who else used the machine: "session 5", "sessions 5-9", "session-5 plans",
# "this session", "round 2", "rounds 1-2", "shared machine", "other jobs", ... History belongs in
# CHANGELOG.md (dated) and in docs/decisions/ pages written as decisions, not in docs, comments
# or configs. A line that must use such words for another meaning (the gap workflow's greedy
# "Round 1" in a report, say) carries the marker `check-docs: allow`.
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
if [ -n "$hits" ]; then
    echo "check-docs: diary markers or machine-sharing remarks in tracked files:" >&2
    echo "$hits" >&2
    echo "check-docs: state the fact without its history (history goes to CHANGELOG.md)." >&2
    exit 1
fi
echo "check-docs: no diary markers in ${#files[@]} tracked files"
