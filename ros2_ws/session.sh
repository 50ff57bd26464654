#!/usr/bin/env bash
# A simulated teaching session on the ROS 2 node graph, recorded to a rosbag2 bag.
#
#   ros2_ws/session.sh [--minutes 20] [--speedup 10] [--seed 0] [--out DIR]
#                      [--p-missing P] [--p-wrong P] [--delay-max S] [--intensity-spread S]
#                      [--nodes game_driver,tutor,gesture,skin_reader,learner]
#                      [--fault TOPIC=DROP[,DELAY[,JITTER]] ...] [--compression zstd|lz4|none]
#                      [--record-camera all|trials|none] [--join] [--lockstep]
#                      [--rule rchp|hebbian|eh|td]
#   ros2_ws/session.sh --from-bag BAG [--learner-params FILE.yaml] [--speedup 10] [--seed 0] [--out DIR]
#   ros2_ws/session.sh --live [--camera SOURCE] [--port 8080] [--minutes 20] [--out DIR]
#                      [--gesture-model FILE] [--resume DIR] [--mute] [--no-browser]
#
# Starts every node with `ros2 run` (the ros2 CLI where one is installed, otherwise the same
# executables from the venv), on its own ROS_DOMAIN_ID (the environment's if set, else a free
# one) with ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST (unless set), on simulated time at a
# speed-up; shows live progress; records every contract topic to ros2_ws/bags/<timestamp>/bag;
# stops every node cleanly; prints the summary, also written to ros2_ws/bags/<timestamp>/summary.json,
# and draws the paper's figures for the session into ros2_ws/bags/<timestamp>/report/ (rps-report).
# The bag's MCAP chunks are compressed (--compression, default zstd).  --record-camera keeps every
# camera frame (all; the default of a simulated session), only those around each trial (trials; the
# default of a live one) or none; a live session records the camera as JPEG (.../image_raw/compressed).
# --nodes chooses which nodes to start, so a real robot or camera can replace some of them.
# An exported ROS_DOMAIN_ID that already has nodes is refused (--join: share it).  The sim clock
# starts held and runs once every node has seen it (rps_common.start_barrier).  A folder without
# room for the bag is refused.  Ctrl-C (SIGTERM, SIGHUP) ends the session as its end does, then
# exits 128 + the signal.  --lockstep: the clock moves on only once every node has done what was
# due (rps_common.lockstep), so that a seed gives the same session whatever the machine's load.
# --rule picks the learner's learning rule (docs/learning_rules.md; default rchp, the paper's).
# --fault puts a lossy link (rps_session fault_relay: drop rate, delay and jitter in s of sim time)
# between the node that publishes TOPIC and every subscriber, the recorder included.
# --from-bag re-teaches a recorded session to a fresh learner: the bag's /clock, moves and rewards
# are replayed (at --speedup) into a new learner (other parameters from --learner-params, a
# learner params file that wins over src/rps_learner/config/learner.yaml), recorded and reported as usual.
# --live: a person is the tutor, on wall-clock time, through the play page at
# http://127.0.0.1:PORT/ (opened in the default browser unless --no-browser): the camera node
# (SOURCE: a device index, a video, a folder of photos, or `browser`, the page's own webcam, the
# default when there is no /dev/video0), the gesture node on hand landmarks (--gesture-model: a
# model of your hand), the learner (--resume DIR: from a earlier live session's checkpoint), the
# game driver, the skin reader, the speech node (--mute: silent), the play page and the recorder.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/.." && pwd)"
minutes=20 speedup=10 seed=0 out="" nodes="game_driver,tutor,gesture,skin_reader,learner"
float() {  # a number as a ROS double parameter ("10" would be an integer and be refused)
    python3 -c 'import sys; print(float(sys.argv[1]))' "$1" 2>/dev/null || { echo "session.sh: $1 is not a number" >&2; exit 2; }
}
check_number() {  # check_number OPTION VALUE LO HI [int]: VALUE a finite number in [LO, HI], or exit 2 naming OPTION
    python3 - "$@" <<'PY' || exit 2
import math, sys
option, text, lo, hi = sys.argv[1:5]
integer = len(sys.argv) > 5
try:
    value = int(text) if integer else float(text)
except ValueError:
    sys.exit(f"session.sh: {option} {text!r}: not {'an integer' if integer else 'a number'}")
if not (math.isfinite(value) and float(lo) <= value <= float(hi)):
    sys.exit(f"session.sh: {option} {text}: must be in [{lo}, {hi}]")
PY
}
tutor_args=() faults=() from_bag="" learner_params="" seed_given=""
live="" camera="" port=8080 gesture_model="" resume="" mute=false open_browser=1
compression=zstd record_camera="" join="" lockstep="" rule=""
while [ $# -gt 0 ]; do
    case "$1" in  # an option that takes a value must have one
        --live|--mute|--no-browser|--join|--lockstep|-h|--help) ;;
        --*) [ $# -ge 2 ] && [[ "$2" != --* ]] || { echo "session.sh: $1 needs a value (see --help)" >&2; exit 2; } ;;
    esac
    case "$1" in
        --minutes) minutes="$2"; shift 2 ;;
        --speedup) speedup="$2"; shift 2 ;;
        --seed) seed="$2"; seed_given=1; shift 2 ;;
        --out) out="$2"; shift 2 ;;
        --nodes) nodes="$2"; shift 2 ;;
        --p-missing) tutor_args+=(-p "p_missing:=$2"); shift 2 ;;
        --p-wrong) tutor_args+=(-p "p_wrong:=$2"); shift 2 ;;
        --delay-max) tutor_args+=(-p "delay_max:=$2"); shift 2 ;;
        --intensity-spread) tutor_args+=(-p "intensity_spread:=$2"); shift 2 ;;
        --fault) faults+=("$2"); shift 2 ;;
        --from-bag) from_bag="$2"; nodes=learner; shift 2 ;;
        --learner-params) learner_params="$2"; shift 2 ;;
        --live) live=1; nodes="camera,gesture,skin_reader,learner,game_driver,speech,play"; shift ;;
        --camera) camera="$2"; shift 2 ;;
        --port) port="$2"; shift 2 ;;
        --gesture-model) gesture_model="$2"; shift 2 ;;
        --resume) resume="$2"; shift 2 ;;
        --mute) mute=true; shift ;;
        --no-browser) open_browser=""; shift ;;
        --compression) compression="$2"; shift 2 ;;
        --record-camera) record_camera="$2"; shift 2 ;;
        --join) join=1; shift ;;
        --lockstep) lockstep=1; shift ;;
        --rule) rule="$2"; shift 2 ;;
        -h|--help) sed -n '2,/^set -euo/p' "$0" | sed '$d'; exit 0 ;;
        *) echo "session.sh: unknown option $1 (see --help)" >&2; exit 2 ;;
    esac
done
# every number checked before anything is made or started
check_number --minutes "$minutes" 0.01 100000
check_number --speedup "$speedup" 0.01 1000  # the sim clock's range
check_number --seed "$seed" 0 2147483647 int
checked=()
for arg in "${tutor_args[@]}"; do  # -p NAME:=VALUE pairs, in the tutor node's ranges, as doubles
    name="${arg%%:=*}" value="${arg#*:=}"
    case "$name" in
        p_missing|p_wrong) check_number "--${name//_/-}" "$value" 0 1 ;;
        delay_max) check_number --delay-max "$value" 0 60 ;;
        intensity_spread) check_number --intensity-spread "$value" 0 0.99 ;;
    esac
    if [ "$arg" = -p ]; then checked+=(-p); else checked+=("$name:=$(float "$value")"); fi
done
tutor_args=("${checked[@]}")
for f in "${faults[@]}"; do
    IFS=, read -r drop delay jitter <<<"${f#*=}"
    [ "${f%%=*}" != "$f" ] && [ -n "$drop" ] || { echo "session.sh: --fault $f: expected TOPIC=DROP[,DELAY[,JITTER]]" >&2; exit 2; }
    check_number "--fault $f: DROP" "$drop" 0 1
    check_number "--fault $f: DELAY" "${delay:-0}" 0 3600
    check_number "--fault $f: JITTER" "${jitter:-0}" 0 3600
done
if [ -n "$out" ] && { [ -e "$out/bag" ] || [ -e "$out/logs" ]; }; then  # a session's folder is never reused
    echo "session.sh: --out $out already holds a session (bag/ or logs/): choose another folder" >&2; exit 2
fi
case "$rule" in ""|rchp|hebbian|eh|td) ;; *) echo "session.sh: --rule $rule: expected rchp, hebbian, eh or td" >&2; exit 2 ;; esac
case "$compression" in zstd|lz4|none) ;; *) echo "session.sh: --compression $compression: expected zstd, lz4 or none" >&2; exit 2 ;; esac
[ -n "$record_camera" ] || { if [ -n "$live" ]; then record_camera=trials; else record_camera=all; fi; }
case "$record_camera" in all|trials|none) ;; *) echo "session.sh: --record-camera $record_camera: expected all, trials or none" >&2; exit 2 ;; esac
if [ -n "$lockstep" ] && { [ -n "$live" ] || [ -n "$from_bag" ]; }; then
    echo "session.sh: --lockstep is for a simulated session (a person and a replay keep their own time)" >&2; exit 2
fi
[ -n "$lockstep" ] && export RPS_LOCKSTEP=1
if [ -n "$live" ]; then  # the live options, checked before anything starts
    [ -n "$camera" ] || { if [ -e /dev/video0 ]; then camera=0; else camera=browser; fi; }
    if [[ "$camera" =~ ^[0-9]+$ ]] && [ ! -e "/dev/video$camera" ]; then
        echo "session.sh: --camera $camera: no camera device /dev/video$camera (--camera browser: the page's webcam)" >&2; exit 2
    elif [ "$camera" != browser ] && ! [[ "$camera" =~ ^[0-9]+$ ]] && [ ! -e "$camera" ]; then
        echo "session.sh: --camera $camera: no such device, video or photo folder (or: browser)" >&2; exit 2
    fi
    [[ "$port" =~ ^[0-9]+$ ]] && [ "$port" -le 65535 ] || { echo "session.sh: --port $port is not a port number" >&2; exit 2; }
    python3 -c 'import socket, sys
s = socket.socket(); s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
try:
    s.bind(("127.0.0.1", int(sys.argv[1])))
except OSError as e:
    sys.exit(f"session.sh: port {sys.argv[1]} is in use ({e.strerror}): choose another with --port")' "$port" || exit 2
    if [ -n "$gesture_model" ]; then
        [ -f "$gesture_model" ] || { echo "session.sh: --gesture-model $gesture_model: no such file" >&2; exit 2; }
        gesture_model="$(cd "$(dirname "$gesture_model")" && pwd)/$(basename "$gesture_model")"
    fi
    if [ -n "$resume" ]; then
        [ -f "$resume/learner_state.npz" ] || { echo "session.sh: --resume $resume: no learner_state.npz there" >&2; exit 2; }
    fi
    [ "$camera" = browser ] && nodes="${nodes/camera,/}"
fi
bash "$root/scripts/setup.sh"
export AMENT_PREFIX_PATH="$root/.venv${AMENT_PREFIX_PATH:+:$AMENT_PREFIX_PATH}"
export PATH="$root/.venv/bin:$PATH"
export ROS_AUTOMATIC_DISCOVERY_RANGE="${ROS_AUTOMATIC_DISCOVERY_RANGE:-LOCALHOST}"
export PYTHONUNBUFFERED=1
if [ -z "${ROS_DOMAIN_ID:-}" ]; then  # a domain no other session on this machine holds
    for id in $(seq 1 101); do
        exec {lockfd}>"/tmp/rps-domain-$id.lock"
        if flock -n "$lockfd"; then export ROS_DOMAIN_ID=$id; break; fi
        exec {lockfd}>&-
    done
elif [ -z "$join" ]; then  # the user's domain: refuse it if another graph is there
    "$root/.venv/bin/python" -m rps_session.domain_check || exit 2
fi
stamp="$(date -u +%Y%m%d-%H%M%S)"
out="${out:-$here/bags/$stamp}"
if [ -n "$from_bag" ]; then
    [ -f "$from_bag/metadata.yaml" ] || { echo "session.sh: --from-bag $from_bag: no rosbag2 directory there" >&2; exit 2; }
    from_bag="$(cd "$from_bag" && pwd)"
    # the recorded session's length: its summary.json (session.sh writes one beside the bag), else
    # the bag's metadata, else its last message
    minutes=$("$root/.venv/bin/python" -c 'import sys
from rps_session.bag_reader import BagReadError, recorded_minutes
try:
    print(recorded_minutes(sys.argv[1]))
except BagReadError as exc:
    sys.exit(f"session.sh: --from-bag: {exc}")' "$from_bag") || exit 2
fi
if [ -n "$learner_params" ]; then
    [ -f "$learner_params" ] || { echo "session.sh: --learner-params $learner_params: no such file" >&2; exit 2; }
    learner_params="$(cd "$(dirname "$learner_params")" && pwd)/$(basename "$learner_params")"
fi
disk_kind=sim
{ [ "$record_camera" = none ] || [ -n "$from_bag" ]; } && disk_kind=none
[ -n "$live" ] && [ "$record_camera" != none ] && disk_kind=live
"$root/.venv/bin/python" -m rps_session.disk_space "$out" "$minutes" "$disk_kind" || exit 2
mkdir -p "$out/logs"
speedup=$(float "$speedup")

run() {  # run PKG EXE [ARGS...] (exec'd): `ros2 run` where the CLI exists, else the same
    # executable from the colcon install (install/<pkg>/lib/<pkg>/), else the venv's
    local pkg="$1" exe="$2"; shift 2
    if command -v ros2 >/dev/null 2>&1; then exec ros2 run "$pkg" "$exe" "$@"; fi
    if [ -x "$here/install/$pkg/lib/$pkg/$exe" ]; then exec "$here/install/$pkg/lib/$pkg/$exe" "$@"; fi
    exec "$root/.venv/bin/$exe" "$@"
}
pids=() pid_names=()
start() {  # start NAME PKG EXE [ARGS...] in the background; its PID is the node's own
    local name="$1"; shift
    (run "$@") >"$out/logs/$name.log" 2>&1 &
    pids+=($!) pid_names+=("$name")
}
stop_pids() {  # SIGTERM, up to 10 s to exit, then SIGKILL
    [ "$#" -gt 0 ] || return 0
    # SIGTERM: background jobs of a script ignore SIGINT; rclpy shuts down cleanly on SIGTERM
    for pid in "$@"; do kill -TERM "$pid" 2>/dev/null || true; done
    for _ in $(seq 1 100); do
        alive=0; for pid in "$@"; do kill -0 "$pid" 2>/dev/null && alive=1; done
        [ "$alive" = 0 ] && break; sleep 0.1
    done
    for pid in "$@"; do kill -KILL "$pid" 2>/dev/null || true; done
}
stop_all() {  # every node, the recorder last: what the others send up to their end (an answer
    #   given as the clock ran out) reaches the bag; all at once, the bag could miss it
    [ "${#pids[@]}" -gt 0 ] || return 0
    local others=() recorder=()
    for i in "${!pids[@]}"; do
        if [ "${pid_names[$i]}" = record ]; then recorder+=("${pids[$i]}"); else others+=("${pids[$i]}"); fi
    done
    stop_pids "${others[@]}"
    [ "${#recorder[@]}" -gt 0 ] && sleep 0.5  # the last messages in flight reach the recorder
    stop_pids "${recorder[@]}"
    pids=() pid_names=()
}
monitor=""
finish() {  # on every way out: the nodes, the monitor and the ready marker go
    stop_all
    if [ -n "$monitor" ]; then stop_pids "$monitor"; fi
    rm -f "$out/ready" "$out/up" "$out/ended"
}
trap finish EXIT
trap 'exit 130' INT; trap 'exit 143' TERM; trap 'exit 129' HUP  # 128 + the signal

# --fault TOPIC=DROP[,DELAY[,JITTER]]: the publishing node's TOPIC goes to /faults<TOPIC>, and a
# fault_relay passes it on to TOPIC
declare -A remaps=()
relays=()
for f in "${faults[@]}"; do  # (their form and numbers were checked at the start)
    topic="${f%%=*}"; IFS=, read -r drop delay jitter <<<"${f#*=}"
    pub=$("$root/.venv/bin/python" -c 'import sys; from rps_common.topics import PUBLISHER; print(PUBLISHER.get(sys.argv[1], ""))' "$topic")
    [ -n "$pub" ] || { echo "session.sh: --fault $f: $topic is no topic a node of the graph publishes" >&2; exit 2; }
    remaps[$pub]="${remaps[$pub]:-} -r $topic:=/faults$topic"
    relays+=("$topic $(float "$drop") $(float "${delay:-0}") $(float "${jitter:-0}")")
done
# --params-file must come before every -p: rcl lets a file given after a -p win over it
sim_time=true
[ -n "$live" ] && sim_time=false  # a person plays on the wall clock
config() {  # the node's parameter file, src/<pkg>/config/<node>.yaml (installed under share/<pkg>/config)
    local pkg
    case "$1" in
        camera|gesture|skin_reader) pkg=rps_perception ;; learner) pkg=rps_learner ;;
        game_driver|speech) pkg=rps_motion ;; tutor) pkg=rps_tutor_sim ;; play) pkg=rps_play ;; *) pkg="" ;;
    esac
    echo "$root/src/$pkg/config/$1.yaml"
}
params() {
    local extra="" file
    file="$(config "$1")"
    [ "$1" = learner ] && [ -n "$learner_params" ] && extra=" --params-file $learner_params"
    [ -f "$file" ] && extra=" --params-file $file$extra"
    echo "--ros-args$extra -p use_sim_time:=$sim_time${remaps[$1]:-}"
}
duration=$(python3 -c 'import sys; print(float(sys.argv[1]) * 60.0)' "$minutes")
IFS=, read -r -a chosen <<<"$nodes"
wait_for=(record)
for n in "${chosen[@]}"; do
    case "$n" in
        game_driver) start game_driver rps_motion game_driver $(params game_driver) -p seed:="$seed" ;;
        tutor) start tutor rps_tutor_sim tutor $(params tutor) -p seed:="$seed" "${tutor_args[@]}" ;;
        # the simulated tutor shows rendered frames: the skin front end reads them best (docs/perception.md)
        gesture) if [ -n "$live" ]; then
                start gesture rps_perception gesture $(params gesture) -p front_end:=landmarks -p debug_image:=true \
                    -p fit_other_sizes:=true ${gesture_model:+-p model_path:="$gesture_model"}
            else
                start gesture rps_perception gesture $(params gesture) -p front_end:=skin
            fi ;;
        camera) start camera rps_perception camera $(params camera) -p source:="$camera" ;;
        speech) start speech rps_motion speech $(params speech) -p mute:=$mute ;;
        play) start play rps_play play $(params play) -p port:="$port" -p session_dir:="$out" \
                -p browser_camera:=$([ "$camera" = browser ] && echo true || echo false) ;;
        skin_reader) start skin_reader rps_perception skin_reader $(params skin_reader) ;;
        learner)  # a --learner-params file may set the seed; --seed, if given, wins
            learner_seed=(-p seed:="$seed")
            [ -n "$learner_params" ] && [ -z "$seed_given" ] && grep -qE '^\s*seed:' "$learner_params" && learner_seed=()
            resumed=() rule_arg=()
            [ -n "$rule" ] && rule_arg=(-p rule:="$rule")
            if [ -n "$resume" ]; then  # a person teaching across days: this session goes on from that one's state
                cp "$resume/learner_state.npz" "$out/learner_state.npz"; resumed=(-p resume:=true)
            fi
            start learner rps_learner learner $(params learner) "${learner_seed[@]}" "${resumed[@]}" "${rule_arg[@]}" \
                -p checkpoint_path:="$out/learner_state.npz" ;;
        *) echo "session.sh: unknown node $n" >&2; exit 2 ;;
    esac
    wait_for+=("$n")
done
sim=(--ros-args -p use_sim_time:=$sim_time)
for i in "${!relays[@]}"; do
    read -r topic drop delay jitter <<<"${relays[$i]}"
    start "fault_relay_$i" rps_session fault_relay "${sim[@]}" -r __node:="fault_relay_$i" -p topic:="$topic" \
        -p drop_rate:="$drop" -p delay:="$delay" -p jitter:="$jitter" -p seed:="$((seed + i))"
    wait_for+=("fault_relay_$i")
done
# the recorder takes one of the camera's two streams: rendered frames raw (lossless, and zstd
# shrinks them sixfold), a live camera's as JPEG (raw, 30 Hz would be some 8 GB in 20 minutes)
skip_stream=/icub/cam/left/image_raw/compressed
[ -n "$live" ] && skip_stream=/icub/cam/left/image_raw
recorded=$("$root/.venv/bin/python" -c 'import sys; from rps_common.topics import CONTRACT
print("[" + ",".join(t for t in CONTRACT if t != sys.argv[1]) + "]")' "$skip_stream")
start record rps_session record "${sim[@]}" -p output:="$out/bag" -p "topics:=$recorded" \
    -p compression:="$compression" -p record_camera:="$record_camera"
if [ -n "$live" ]; then
    echo "live session: ${minutes} min, camera ${camera}, ROS_DOMAIN_ID=${ROS_DOMAIN_ID}, nodes: ${nodes}; logs in $out/logs"
else
    echo "session: ${minutes} min at ${speedup}x, seed ${seed}, ROS_DOMAIN_ID=${ROS_DOMAIN_ID}, nodes: ${nodes}; logs in $out/logs"
fi
names=$(IFS=,; echo "${wait_for[*]}")
barrier=false  # a simulated session's clock starts held, and runs once every node has seen it
[ -z "$live" ] && [ -z "$from_bag" ] && barrier=true
(run rps_session monitor "${sim[@]}" -p duration:="$duration" -p "wait_for:=[$names]" -p up_file:="$out/up" \
    -p ready_file:="$out/ready" -p clock_barrier:=$barrier -p end_file:="$out/ended") &
monitor=$!
died_early() {  # a node that exits before the end (a refused parameter, a crash): say which, and why
    for i in "${!pids[@]}"; do
        if ! kill -0 "${pids[$i]}" 2>/dev/null; then
            local rc=0; wait "${pids[$i]}" 2>/dev/null || rc=$?
            echo "session.sh: node ${pid_names[$i]} stopped early (exit $rc); the end of its log:" >&2
            tail -n 5 "$out/logs/${pid_names[$i]}.log" >&2
            kill -TERM "$monitor" 2>/dev/null || true
            return 0
        fi
    done
    return 1
}
for _ in $(seq 1 3000); do  # up to 300 s: nodes compiling their kernels on a cold cache take a while
    [ -e "$out/up" ] && break
    kill -0 "$monitor" 2>/dev/null || break
    died_early && exit 1
    sleep 0.1
done
[ -e "$out/up" ] || { echo "session.sh: the nodes did not come up (see $out/logs)" >&2; exit 1; }
interrupted=""
# from here Ctrl-C (or SIGTERM, SIGHUP) ends the session as its end does: nodes stopped, bag
# closed, the summary and report written, for the minutes it ran; then exit 128 + the signal
interrupt() { interrupted=$1; kill -TERM "$monitor" 2>/dev/null || true; }
trap 'interrupt 130' INT; trap 'interrupt 143' TERM; trap 'interrupt 129' HUP
if [ -n "$from_bag" ]; then  # the recording drives the clock and the game; it ends the session
    replay_topics=(/clock /rps/robot_move /rps/tutor_move /rps/reward)
    # every replayed topic is read by the learner, the recorder and the monitor: the replay starts
    # once all three have matched (with 2, the learner and the monitor could match first and the
    # recorder miss the first messages; a CI run once re-recorded 6 of 7 robot moves)
    (run rps_session replay "$from_bag" --rate "$speedup" --topics "${replay_topics[@]}" --wait-subscribers 10 \
        --min-subscribers 3) \
        >"$out/logs/replay.log" 2>&1 &
    replay=$!
    while kill -0 "$replay" 2>/dev/null && [ -z "$interrupted" ]; do died_early && exit 1; sleep 0.5 || true; done
    if [ -n "$interrupted" ]; then
        kill -TERM "$replay" 2>/dev/null || true; wait "$replay" || true
    else
        wait "$replay" || { echo "session.sh: the replay failed:" >&2; tail -n 5 "$out/logs/replay.log" >&2; exit 1; }
    fi
    sleep 1  # the last messages reach the learner and the recorder
    kill -TERM "$monitor" 2>/dev/null || true
elif [ -n "$live" ]; then  # the wall clock runs: the game starts as soon as every node is up
    url="http://127.0.0.1:$port/"
    echo "play at $url  (hold the left or right arrow key to touch the robot's left or right forearm; Ctrl-C ends)"
    if [ -n "$open_browser" ]; then
        "$root/.venv/bin/python" -m webbrowser -t "$url" >/dev/null 2>&1 || echo "open $url in a browser" >&2
    fi
else
    stepped=()
    [ -n "$lockstep" ] && stepped=(-p lockstep:=true -p "lockstep_nodes:=[$names,monitor]")
    start sim_clock rps_tutor_sim sim_clock --ros-args -p speedup:="$speedup" -p hold:=true "${stepped[@]}"
fi
while kill -0 "$monitor" 2>/dev/null; do  # until the session is over; stop if a node dies
    [ -n "$interrupted" ] && break  # Ctrl-C: the nodes stop of it too, which is not dying early
    died_early && exit 1
    sleep 0.5 || true  # a sleep cut short by Ctrl-C fails, which set -e must not take as the end
done
monitor_rc=0
wait "$monitor" || monitor_rc=$?
stop_all
rm -f "$out/ready" "$out/up"
if [ -n "$interrupted" ]; then  # the session's length is what ran: the monitor's session time at its end
    ended=$(cat "$out/ended" 2>/dev/null || echo 0); rm -f "$out/ended"
    echo "session.sh: interrupted at t = $ended s" >&2
    minutes=$(python3 -c 'import sys; print(max(round(float(sys.argv[1]) / 60, 3), 0.001))' "$ended")
elif [ "$monitor_rc" != 0 ]; then
    echo "session.sh: the monitor stopped early (exit $monitor_rc); the end of its output is above" >&2
    exit 1
fi
"$root/.venv/bin/rps-report" "$out/bag" --out "$out/report" --minutes "$minutes" --quiet >/dev/null
"$root/.venv/bin/rps-session-summary" "$out/bag" --minutes "$minutes" --out "$out/summary.json" --headline
echo "bag: $out/bag   summary: $out/summary.json   figures: $out/report/report.html"
[ -z "$interrupted" ] || exit "$interrupted"
