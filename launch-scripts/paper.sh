#!/usr/bin/env bash
# The MADER paper's simulations (docs/paper.md): Table III (one agent in a corridor of 50-250
# obstacles, MINVO, Bernstein and B-spline bases), Fig. 14/15 (8, 16 and 32 agents swapping in a
# forest of obstacles, on a circle and on a sphere), Table IV (the 8-agent square swap) and the
# demo with other seeds. Each cell is K runs of swap.sh at the rate of swap.sh's default rule;
# run k of a cell draws its obstacles from seed S + k - 1. Then docs/paper.md is written from
# every cell that has runs in OUT, our figures beside the paper's, and the corridor cells' speed
# profiles drawn into OUT/plots/ (docs/plots.md).
#   paper.sh --runs K --out DIR [--only CELL[,CELL]] [--seed-base S] [--doc FILE]
#            [--scenario-dir DIR] [--list]
#     --only          the cells to run (names as --list prints them); the others are not run
#                     but their rows already in OUT still go into the document
#     --seed-base S   run k has seed S + k - 1 (default 1)
#     --doc FILE      the document (default docs/paper.md); --doc - writes none
#     --scenario-dir  where the paper_*.yaml scenarios are (default launch-scripts/scenarios)
#     --list          print the cells and their swap.sh arguments, run nothing
# Resumable: a run whose report.json exists (and was not interrupted) is kept, so a sweep goes on
# where it stopped with the same arguments, and a larger K adds runs. Leaves no process behind.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
sc="$root/launch-scripts/scenarios"
runs="" out="" only="" seed_base=1 doc="$root/docs/paper.md" list=0 paper_dir="$sc"
usage() { sed -n '2,18p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//' >&2; exit 2; }
die() { echo "paper.sh: $*" >&2; exit 2; }
while (($#)); do
  case "$1" in
    --runs|--out|--only|--seed-base|--doc|--scenario-dir)
      (($# >= 2)) || die "$1 needs a value"
      case "$1" in
        --runs) runs="$2" ;;
        --out) out="$2" ;;
        --only) only="$2" ;;
        --seed-base) seed_base="$2" ;;
        --doc) doc="$2" ;;
        --scenario-dir) paper_dir="$2" ;;
      esac
      shift 2 ;;
    --list) list=1; shift ;;
    -h|--help) usage ;;
    *) echo "paper.sh: unknown argument $1" >&2; usage ;;
  esac
done

# ---------------------------------------------------------------- the cells
# label;kind;scenario;seeded (1: run k has its own seed);agent basis;the paper's figures
# (cells appended to our row, in the columns of paper_cols below).
bases=(minvo bernstein bspline)
# Table III of the paper: "stops|time s" per basis and obstacle count; mean vx of Fig. 11 (the
# corridor of Fig. 10, 100 obstacles).
declare -A t3=(
  [bspline50]="4.6 ± 2.50 | 19.61 ± 1.67" [bspline100]="9.0 ± 2.40 | 26.17 ± 3.04"
  [bspline150]="9.1 ± 2.31 | 26.97 ± 3.24" [bspline200]="12.1 ± 2.77 | 32.69 ± 4.61"
  [bspline250]="14.10 ± 4.09 | 39.81 ± 9.76"
  [bernstein50]="5.0 ± 2.0 | 19.07 ± 1.08" [bernstein100]="7.4 ± 2.36 | 22.59 ± 1.33"
  [bernstein150]="6.5 ± 1.72 | 23.23 ± 1.43" [bernstein200]="7.2 ± 2.49 | 24.65 ± 2.54"
  [bernstein250]="8.4 ± 2.80 | 27.94 ± 4.16"
  [minvo50]="1.1 ± 0.74 | 16.62 ± 0.61" [minvo100]="1 ± 0.94 | 17.55 ± 0.98"
  [minvo150]="2.7 ± 1.70 | 20.48 ± 2.26" [minvo200]="4.2 ± 1.87 | 22.47 ± 2.19"
  [minvo250]="8.1 ± 3.45 | 27.78 ± 3.83"
)
declare -A vx=([minvo]="4.15" [bernstein]="3.23" [bspline]="2.79")
# The corridor cells fly each basis with the agent's 4 intervals (MADER's num_pol) and, as
# corridorN-BASIS6, with 6 (docs/paper.md, "Six intervals"); both beside the paper's row.
cells=()
for n in 50 100 150 200 250; do
  for b in "${bases[@]}"; do
    v="-"
    ((n == 100)) && v="${vx[$b]}"
    cells+=("corridor$n-$b;corridor;$paper_dir/paper_corridor$n.yaml;1;$b;${t3[$b$n]} | $v")
    cells+=("corridor$n-${b}6;corridor;$paper_dir/paper_corridor$n.yaml;1;${b}6;${t3[$b$n]} | $v")
  done
done
# Fig. 14/15: stops per agent (Sec. VI-B). The circle figures are two in the text (0.188 and 1.5,
# read as 16 and 32 agents); the one for 8 agents is not legible.
declare -A fig_stops=([circle8]="-" [circle16]="0.188" [circle32]="1.5"
                      [sphere8]="0.125" [sphere16]="0.125" [sphere32]="1.0")
for w in circle sphere; do
  for n in 8 16 32; do
    cells+=("$w$n;swarm;$paper_dir/paper_$w$n.yaml;1;;${fig_stops[$w$n]}")
  done
done
# Table IV, MADER's row: t1st start | tlast start | t1st end, total, distance, safety ratio.
cells+=("square8;square;$sc/square8.yaml;0;;0.550 | 2.468 | 7.975 | 10.262 | 82.487 | 1.577")
cells+=("demo-seeds;seeds;$sc/demo.yaml;1;;")
declare -A paper_cols=(
  [corridor]="paper stops | paper time s | paper mean vx m/s"
  [swarm]="paper stops per agent"
  [square]="paper t1st start | paper tlast start | paper t1st end | paper total s | paper distance m | paper safety ratio"
  [seeds]=""
)

field() { local IFS=';' f; read -r -a f <<<"$1"; echo "${f[$2]:-}"; }
label_of() { echo "${1%%;*}"; }
# The swap.sh arguments of a cell ({seed} is the run's seed).
swap_args() {
  local c="$1" kind scen seeded basis
  kind="$(field "$c" 1)" scen="$(field "$c" 2)" seeded="$(field "$c" 3)" basis="$(field "$c" 4)"
  local a="--scenario $scen"
  ((seeded)) && a+=" --seed {seed}"
  [[ -n "$basis" ]] && a+=" --config $out/config/$basis.yaml"
  echo "$a"
}

if ((list)); then
  [[ -n "$out" ]] || out="OUT"
  for c in "${cells[@]}"; do
    scen="$(field "$c" 2)"
    miss=""
    [[ -f "$scen" ]] || miss="   (missing: $scen)"
    a="$(swap_args "$c")"
    echo "$(label_of "$c"): swap.sh ${a//$root\//}$miss"
  done
  exit 0
fi

[[ -n "$runs" ]] || die "--runs K is required"
[[ "$runs" =~ ^[1-9][0-9]{0,3}$ ]] || die "--runs must be an integer in [1, 9999], not '$runs'"
[[ -n "$out" ]] || die "--out DIR is required"
[[ "$seed_base" =~ ^[0-9]{1,9}$ ]] || die "--seed-base must be an integer in [0, 999999999], not '$seed_base'"
[[ -d "$paper_dir" ]] || die "--scenario-dir '$paper_dir' is not a folder"
selected=()
if [[ -n "$only" ]]; then
  IFS=',' read -r -a want <<<"$only"
  for w in "${want[@]}"; do
    found=0
    for c in "${cells[@]}"; do [[ "$(label_of "$c")" == "$w" ]] && found=1; done
    ((found)) || die "no cell '$w' (paper.sh --list prints them)"
  done
  for c in "${cells[@]}"; do [[ ",$only," == *",$(label_of "$c"),"* ]] && selected+=("$c"); done
else
  selected=("${cells[@]}")
fi
missing=()
for c in "${selected[@]}"; do
  scen="$(field "$c" 2)"
  [[ -f "$scen" ]] || missing+=("$(label_of "$c"): $scen")
done
((${#missing[@]} == 0)) || die "scenario files missing (see --scenario-dir): $(printf '%s; ' "${missing[@]}")"

# The run in progress: stopped (and its folder removed: it is not a run) on INT or TERM.
child="" current=""
exec 3>&2  # the trap runs inside run_child's redirections: it speaks on the original stderr
# shellcheck disable=SC2317  # run by the trap
on_signal() {
  trap '' INT TERM
  if [[ -n "$child" ]]; then
    kill -TERM "$child" 2>/dev/null || true
    wait "$child" 2>/dev/null || true
  fi
  [[ -n "$current" ]] && rm -rf "$current" "$current.log"
  echo "paper.sh: interrupted${current:+ (the run in $current is discarded)}" >&3
  exit 130
}
trap on_signal INT TERM
# Runs a command as the child the trap stops; its exit code.
run_child() {
  "$@" &
  child=$!
  local rc=0
  wait "$child" || rc=$?
  child=""
  return "$rc"
}

# Only the programs a run needs.
bin="$root/build"
if [[ -f "$bin/CMakeCache.txt" ]]; then
  run_child cmake --build "$bin" -j "$(nproc)" --target mader-agent mader-monitor mader-obstacles \
    mader-scenario mader-summary >/dev/null
else
  run_child bash "$root/launch-scripts/build.sh" >/dev/null
fi
mkdir -p "$out/config"
out_arg="$out"  # as given, for the commands in the document
out="$(cd "$out" && pwd)"
for b in "${bases[@]}"; do
  printf 'basis: %s\nradius: 4\n' "$b" > "$out/config/$b.yaml"
  printf 'basis: %s\nradius: 4\nnum_pol: 6\n' "$b" > "$out/config/${b}6.yaml"
done


done_run() { [[ -f "$1/report.json" ]] && ! grep -q '"end_reason": "interrupted"' "$1/report.json"; }

# A cell's run folders in OUT, in run order; its row from all of them (made afresh from the
# reports every time, so a row never lags behind the runs or the columns).
run_dirs() { find "$out/$1/" -mindepth 1 -maxdepth 1 -type d -name 'run[0-9]*' 2>/dev/null | sort -V; }
cell_row() {
  local c="$1" label kind paper
  label="$(label_of "$c")" kind="$(field "$c" 1)" paper="$(field "$c" 5)"
  local ds extra=(--extra "$paper")
  [[ -n "$paper" ]] || extra=()
  mapfile -t ds < <(run_dirs "$label")
  ((${#ds[@]})) || return 0
  "$bin/monitor/mader-summary" --paper "$kind" --label "$label" ${extra[@]+"${extra[@]}"} "${ds[@]}" || true
}

for c in "${selected[@]}"; do
  label="$(label_of "$c")" kind="$(field "$c" 1)" seeded="$(field "$c" 3)" paper="$(field "$c" 5)"
  args="$(swap_args "$c")"
  for ((i = 1; i <= runs; i++)); do
    d="$out/$label/run$i"
    done_run "$d" && continue
    rm -rf "$d"
    mkdir -p "$d"
    seed=$((seed_base + i - 1)) seed_note=""
    ((seeded)) && seed_note=" (seed $seed)"
    # shellcheck disable=SC2206  # the arguments are words
    a=(${args//\{seed\}/$seed})
    current="$d"
    if run_child bash "$root/launch-scripts/swap.sh" "${a[@]}" --out "$d" > "$d.log" 2>&1; then
      s=ok
    else
      s=FAILED
    fi
    current=""
    echo "$label run $i$seed_note: $s ($(grep -E '^end:' "$d.log" | head -1))" >&2
  done
  cell_row "$c"
  {
    dir_arg=""
    [[ "$paper_dir" == "$sc" ]] || dir_arg=" --scenario-dir $paper_dir"
    k="$(run_dirs "$label" | wc -l)"  # with the runs of earlier, larger sweeps
    echo "bash launch-scripts/paper.sh --runs $k --out $out_arg --only $label --seed-base $seed_base$dir_arg"
    shown="${args//$root\//}"
    seeds=""
    ((seeded)) && seeds=" (S = $seed_base..$((seed_base + k - 1)))"
    echo "  # $(date -u +%Y-%m-%d), $(nproc) cores; each run: swap.sh ${shown//\{seed\}/S}$seeds"
  } > "$out/$label.cmd"
done

# The corridor's speed profile, vx against x and t (the paper's Fig. 11; docs/plots.md):
# OUT/plots/corridor_speed_<cell>.png for every corridor cell with runs.
if compgen -G "$out/corridor*-*/run*/run.jsonl" >/dev/null; then
  run_child bash "$root/launch-scripts/plots.sh" --corridor "$out" >&2 ||
    echo "paper.sh: the corridor speed figures failed" >&2
fi
[[ "$doc" != "-" ]] || exit 0
# ---------------------------------------------------------------- the document
section() {  # KIND TITLE: the header and every row of that kind in OUT, in the cells' order
  local kind="$1" c label any=0
  for c in "${cells[@]}"; do
    label="$(label_of "$c")"
    [[ "$(field "$c" 1)" == "$kind" && -f "$out/$label.cmd" ]] && any=1
  done
  if ((!any)); then
    echo "(no runs yet: \`bash launch-scripts/paper.sh --runs K --out DIR --only CELL\`)"
    echo
    return
  fi
  local ex=(--extra "${paper_cols[$kind]}")
  [[ -n "${paper_cols[$kind]}" ]] || ex=()
  "$bin/monitor/mader-summary" --paper "$kind" --header ${ex[@]+"${ex[@]}"}
  for c in "${cells[@]}"; do
    label="$(label_of "$c")"
    [[ "$(field "$c" 1)" == "$kind" && -f "$out/$label.cmd" ]] && cell_row "$c" 2>/dev/null
  done
  echo
  echo "Commands (one per cell; the date and the cores of the machine that made the row):"
  echo
  echo '```'
  for c in "${cells[@]}"; do
    label="$(label_of "$c")"
    [[ "$(field "$c" 1)" == "$kind" && -f "$out/$label.cmd" ]] && cat "$out/$label.cmd"
  done
  echo '```'
  echo
}
mkdir -p "$(dirname "$doc")"
# The hand-written reading of the figures (from its heading to the end) is kept as it is.
reading=""
[[ -f "$doc" ]] && reading="$(sed -n '/^## Reading the figures$/,$p' "$doc")"
{
  sed -n '/^#DOC-HEAD$/,/^#DOC-END$/p' "${BASH_SOURCE[0]}" | sed '1d;$d' | sed 's/^# \{0,1\}//'
  echo
  echo "Written by \`launch-scripts/paper.sh\` on $(date -u +%Y-%m-%d) ($(nproc) cores), from the runs"
  echo "in \`$out_arg\`."
  echo
  echo "## Table III: one agent in the corridor"
  echo
  section corridor
  echo "## Fig. 14/15: swaps in the forest (circle and sphere)"
  echo
  section swarm
  echo "## Table IV: the 8-agent square swap"
  echo
  section square
  echo "## The demo with other seeds"
  echo
  section seeds
  [[ -z "$reading" ]] || printf '%s\n' "$reading"
} > "$doc.tmp.$$"
mv "$doc.tmp.$$" "$doc"
echo "wrote $doc"
exit 0

#DOC-HEAD
# # The MADER paper's simulations, reproduced
#
# `launch-scripts/paper.sh` runs the simulations of Sec. VI of the MADER paper with this
# project's agents (each its own process over Cyclone DDS on loopback, the monitor measuring what
# was flown) and writes this file: our figures, then the paper's in the last columns. Every cell
# is K runs of `swap.sh` at the rate of its default rule (docs/runtime.md, "The default rate"; the
# `rate` column says which rate the runs had), run k drawing its obstacles from its own seed
# (`swap.sh --scenario FILE --seed S`, docs/scenarios.md). Means are over the runs, `±` is the
# sample standard deviation (n − 1); times to the goal and the Table IV times are over the runs in
# which every agent reached its goal (`runs at goal` says how many). The rows are
# `mader-summary --paper corridor|swarm|square|seeds` over the runs' `report.json` (the monitor's
# metrics), made afresh from the run folders each time this file is written; `starved runs`
# counts the runs whose agents did not get the CPU they needed (docs/runtime.md, "Compute share"),
# whose figures are the machine's more than the planner's.
#
# ## What the figures are
#
# - **Stop** (the monitor's definition, `AgentMetrics::stops`): an entry of the agent into rest,
#   ‖v‖ < 1 mm/s, exactly per piece of the flown path (roots of the speed polynomial, so a rest
#   between two samples counts), before its arrival; the rest at the start and the rest of the
#   arrival are not stops. The paper reports "the number of times the UAV had to stop" without
#   saying how it tells a stop; this is our reading.
# - **Time to goal**, **completion**: the arrival (the first time after which the agent stays
#   within `goal_radius` of its goal and at rest until the end of the run) from simulation time 0,
#   when the agents get their goals and start planning; completion is the last agent's.
# - **Mean vx**: per agent (p(arrival) − p(departure)) / (arrival − departure) along x, the mean
#   of v_x over its flight, which is what the mean of the paper's velocity histogram (Fig. 11) is;
#   the departure is the end of the rest at the start.
# - **Collisions**: overlaps of boxes (agent–agent and agent–obstacle) on the monitor's 1 ms grid
#   over the true obstacle motions; `collision-free runs` have none, `collision events` counts
#   every maximal overlap interval of a pair.
# - **Table IV's times**. The paper gives, for the planners that replan,
#   t_1st start | t_last start | t_1st end (its Fig. 13) and a total. From its rows (MADER:
#   0.550 | 2.468 | 7.975 and total 10.262; decNS_Search, u = 5: 0.002 | 0.051 | 9.096 and 9.169)
#   the total is neither their sum nor t_1st end, but later than t_1st end by 0.07–2.3 s: the time
#   the last agent reaches its goal, t_last end. For the planners without replanning the total is
#   computation + execution (SCP: 1.150 + 7.215 = 8.366), with t = 0 when planning starts, so the
#   total is the time to the last arrival in both cases. We use: t = 0 when the agents get their
#   goals; **computation** = t_1st start (the first agent's departure: planning before anyone
#   moves), also t_last start (the last departure); **execution** = t_last end − t_1st start
#   (from the first agent moving to the last at its goal); **total** = computation + execution =
#   t_last end (the completion). t_1st end is the first arrival. Times are simulation seconds
#   (equal to wall seconds at rate 1). **Total distance**: the sum over the agents of the arc length
#   flown (mean over the runs, as the paper's "mean of 5 runs").
# - **Safety ratio** (the minimum over all the runs, as in the paper). Table IV takes it from the
#   compared works, where agents are spheres: min over time and pairs of ‖p_i − p_j‖ / (r_i + r_j),
#   < 1 a collision. MADER's agents are boxes; we report two: the monitor's box ratio,
#   max_k |Δ_k| / (h_i,k + h_j,k) (< 1 exactly when the boxes overlap, 1 at contact), and the
#   Euclidean one, ‖p_i − p_j‖ / (s_i + s_j) with s the agent's largest half-extent (its "radius":
#   the spheres' definition applied to boxes of half-side s). Which one is the paper's 1.577:
#   MADER's separating planes let boxes pass close to contact, so in an 8-agent swap through the
#   centre the closest pair is near contact. Near contact, the box ratio is ≈ 1 (1.577 would be a
#   gap of 0.58 box widths), while the Euclidean ratio of cubes at contact is between 1 (face to
#   face) and √3 ≈ 1.73 (corner to corner), √2 ≈ 1.41 for an edge-on pass in a plane; 1.577 lies in
#   that band, so the Euclidean definition over the half-sides fits the paper's figure (the
#   Euclidean distance over the sum of the circumscribed spheres' radii, s√3, would put contact at
#   ≤ 1 and 1.577 far from it). The Table IV row below gives both. If the reading is right, a
#   square8 run (its agents at z = 1, in one plane) shows a box ratio near 1 and a Euclidean
#   ratio near √2, more where agents climb over each other.
#
# The worlds (the paper_*.yaml scenarios): the corridor of Table III (one agent, v_max 5 m/s,
# a_max (20, 20, 9.6) m/s², planning sphere r = 4 m, 50–250 obstacles), the forest of the
# multi-agent figures (Fig. 14: 25 pillars and 25 moving boxes; Fig. 15: 18 and 52), the square of
# Table IV (square8.yaml: 8 agents, no obstacles), and demo.yaml. The bases of Table III are the
# agent setting `basis` (with `radius: 4`), through `swap.sh --config`; a cell whose name ends in
# 6 (`corridor100-minvo6`) also sets `num_pol: 6`, six intervals per plan instead of the agent's
# (and MADER's) four ("Six intervals in the corridor", below).
#DOC-END
