#!/usr/bin/env bash
# Mutation testing of ftloc-core with cargo-mutants (docs/testing.md): each
# mutant of the given files is built with the `mutants` profile and must make
# a test of ftloc-core fail. Not in CI (about an hour for the five files of
# issue 19 on the 2-core machine).
#
#   scripts/mutants.sh                                   # line, lsq, paper, robust, events/
#   scripts/mutants.sh crates/ftloc-core/src/line.rs     # one file
#   MUTANTS_ARGS="--list" scripts/mutants.sh             # list the mutants only
#   MUTANTS_ARGS="--cargo-arg=--lib" scripts/mutants.sh F # only the unit tests: build and run the lib target only
#
# Results: target/mutants/mutants.out/{caught,missed,timeout,unviable}.txt.
set -euo pipefail
cd "$(dirname "$0")/.."
if ! command -v cargo-mutants >/dev/null; then
  echo "scripts/mutants.sh: cargo-mutants is not installed; install it with: cargo install cargo-mutants --locked" >&2
  exit 2
fi
files=("$@")
if [ ${#files[@]} -eq 0 ]; then
  files=(crates/ftloc-core/src/line.rs crates/ftloc-core/src/lsq.rs crates/ftloc-core/src/paper.rs
         crates/ftloc-core/src/robust.rs 'crates/ftloc-core/src/events/*.rs')
fi
mkdir -p target # cargo-mutants creates target/mutants but not its parent (a fresh worktree)
args=()
for f in "${files[@]}"; do
  args+=(--file "$f")
done
# Mutants that cannot change behaviour (docs/testing.md, "Equivalent
# mutants"), left out so that the score counts only real gaps:
exclude=(
  # The fast path of the 3x3 inverse: its result is the exact adjugate
  # inverse, and when it declines, the eigen path returns the same inverse.
  # `None` always declines; `==` makes the predicate false except at exact
  # floating-point coincidences (e1 = 0 or e2 = 0 with the other invariants
  # positive is impossible for a symmetric matrix; e3 = 0 fails the ratio
  # test); `>=` differs only at those equalities.
  'replace NormalSystem::certain_inverse -> Option<Matrix3<f64>> with None'
  'replace > with == in NormalSystem::certain_inverse'
  'replace > with >= in NormalSystem::certain_inverse'
  # The eigen floor `λmin > 1e-14 λmax && λmax > 0`: `>=` differs only at
  # exact equality (and λmax = 0 forces λmin = 0).
  'replace > with >= in NormalSystem::solve_full'
  # `inverse` runs only for an observable estimate, whose solve_full on the
  # same system already required λmin > 1e-14 λmax > 0.
  'replace \|\| with && in NormalSystem::inverse'
  # The cold GLS passes stop once the point moves < 1e-13 m; without that
  # check the remaining passes stay at the fixed point (performance only).
  'delete match arm \(Some\(x\), Some\(y\), None\) in solve_impl'
)
for re in "${exclude[@]}"; do
  args+=(--exclude-re "$re")
done
# The mutants' builds share one target directory that outlives the run, so
# that the dependencies are built once, not once per run (cargo-mutants builds
# each mutant in a fresh copy of the tree; without this it builds its
# dependencies there first, several minutes on the shared machine).
export CARGO_TARGET_DIR="${MUTANTS_TARGET_DIR:-$PWD/target/mutants-target}"
# No debug info in the mutants' builds: most of a mutant's time is building
# and linking ftloc-core's test binaries, and nobody debugs a mutant.
export CARGO_PROFILE_MUTANTS_DEBUG=false
# shellcheck disable=SC2086
exec cargo mutants --package ftloc-core --test-package ftloc-core --profile mutants \
  --output target/mutants "${args[@]}" ${MUTANTS_ARGS:-}
