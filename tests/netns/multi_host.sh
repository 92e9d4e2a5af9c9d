#!/usr/bin/env bash
# MultiHostOverNetworkNamespaces: card, host and controller on three "machines" (Linux network
# namespaces, each with its own IPv4 address on one bridge), talking over UDP only, and every
# estimate has to arrive: per axis and estimator, sequence numbers 0..N-1, in order.
#
#   tests/netns/multi_host.sh EDGESTAMP_CLI PLUGIN [peers|server] [SECONDS]
#
#   peers   (default) discovery by unicast initial peers: dds.transport udp, dds.interfaces
#           the node's own address, dds.peers the other two (no multicast anywhere)
#   server  discovery through a Fast DDS discovery server (`fast-discovery-server`, what `fastdds discovery` runs; fastdds-tools)
#           in the host's namespace: dds.transport xml with
#           examples/deployment/discovery_server_client.xml
#
# Needs root (CAP_NET_ADMIN, CAP_SYS_ADMIN) and iproute2; exits 77 (ctest: skipped) with the
# reason where namespaces, veth pairs or bridges cannot be created. Namespace names carry this
# shell's pid, so parallel runs never collide; everything is removed on exit, and namespaces a
# killed run left behind (its pid gone) are removed by the next run.
set -euo pipefail

usage() {
  echo "usage: $0 EDGESTAMP_CLI PLUGIN [peers|server] [SECONDS]" >&2
  exit 2
}
[ $# -ge 2 ] || usage
cli=$1
plugin=$2
discovery=${3:-peers}
seconds=${4:-3}
case "$discovery" in peers | server) ;; *) usage ;; esac
[ -x "$cli" ] || { echo "multi_host: $cli: not an executable" >&2; exit 2; }
[ -f "$plugin" ] || { echo "multi_host: $plugin: no such plugin" >&2; exit 2; }
source_dir=$(cd "$(dirname "$0")/../.." && pwd)
profile=$source_dir/examples/deployment/discovery_server_client.xml

# Short and at 1 kHz: long enough that discovery, reliable repair and the deadline all play a
# part, short enough for every CI run.
rate_hz=1000
axes=2
estimators=2 # naive, ts_skip3 below
periods=$((seconds * rate_hz))
domain=42
subnet=10.77.0
declare -A address=([card]=$subnet.1 [host]=$subnet.2 [ctl]=$subnet.3)
nodes=(card host ctl)

prefix=edgestamp-$$
bridge_ns=$prefix-br
work=$(mktemp -d "${TMPDIR:-/tmp}/edgestamp-netns.XXXXXX")
pids=()
created=()

skip() {
  echo "SKIPPED: $*" >&2
  exit 77
}

cleanup() {
  local rc=$?
  trap - EXIT INT TERM
  # Stop our nodes first: a namespace lives on (with its links) while a process is in it.
  local pid
  for pid in "${pids[@]}"; do kill -TERM "$pid" 2>/dev/null || true; done
  for _ in $(seq 20); do
    local alive=0
    for pid in "${pids[@]}"; do kill -0 "$pid" 2>/dev/null && alive=1; done
    [ $alive -eq 0 ] && break
    sleep 0.1
  done
  for pid in "${pids[@]}"; do kill -KILL "$pid" 2>/dev/null || true; done
  # Deleting a namespace deletes the veth ends in it, and with them their peers on the bridge.
  local ns
  for ns in "${created[@]}"; do ip netns del "$ns" 2>/dev/null || true; done
  rm -rf "$work"
  exit $rc
}
trap cleanup EXIT
trap 'exit 130' INT
trap 'exit 143' TERM

# Prints the logs of every node: what ctest --output-on-failure shows.
fail() {
  echo "FAILED: $*" >&2
  local log
  for log in "$work"/*.out "$work"/*.err; do
    [ -s "$log" ] || continue
    echo "--- ${log##*/} (last 20 lines)" >&2
    tail -n 20 "$log" >&2
  done
  exit 1
}

# Runs an `ip` command of the set-up; a failure there means this machine cannot do it.
setup() {
  local out
  out=$("$@" 2>&1) || skip "'$*' failed: ${out:-no message} (network namespaces, veth pairs and bridges need root and kernel support)"
}

[ "$(id -u)" -eq 0 ] || skip "needs root to create network namespaces (uid $(id -u))"
command -v ip >/dev/null || skip "needs 'ip' from iproute2 (apt-get install iproute2)"
if [ "$discovery" = server ]; then
  command -v fast-discovery-server >/dev/null || skip "needs fast-discovery-server from fastdds-tools for the discovery server"
  [ -f "$profile" ] || fail "$profile: missing"
fi

# Namespaces of killed runs (SIGKILL, a ctest timeout) whose shell is gone.
for ns in $(ip netns list 2>/dev/null | awk '{print $1}' | grep -E '^edgestamp-[0-9]+-' || true); do
  owner=${ns#edgestamp-}
  owner=${owner%%-*}
  kill -0 "$owner" 2>/dev/null || ip netns del "$ns" 2>/dev/null || true
done

# One namespace per machine plus one for the switch, so that nothing is added to the root
# namespace's network (its firewall, its routes) and parallel runs may use the same subnet.
setup ip netns add "$bridge_ns"
created+=("$bridge_ns")
setup ip netns exec "$bridge_ns" true # mounts /sys: fails in some restricted containers
setup ip -n "$bridge_ns" link add br0 type bridge
setup ip -n "$bridge_ns" link set br0 up
for node in "${nodes[@]}"; do
  ns=$prefix-$node
  setup ip netns add "$ns"
  created+=("$ns")
  # Created straight in the two namespaces: no name is ever taken in the root namespace.
  setup ip link add eth0 netns "$ns" type veth peer name "$node" netns "$bridge_ns"
  setup ip -n "$bridge_ns" link set "$node" master br0 up
  setup ip -n "$ns" addr add "${address[$node]}/24" dev eth0
  setup ip -n "$ns" link set eth0 up
  setup ip -n "$ns" link set lo up
done

# The test asserts every batch and every estimate, so the histories are deep enough that a
# node slowed by a sanitizer or a loaded machine still has each sample repaired (the default
# keep-last 16 repairs only the last 16 ms at 1 kHz, and a card stalled longer skips).
histories="events: {depth: 1000}, estimates: {depth: 1000}"

# Each node's configuration: its own address as the only interface, the other two as peers.
# Pairs not listed as a peer still meet: a participant that is contacted answers.
config() {
  local node=$1 others=() other
  for other in "${nodes[@]}"; do [ "$other" = "$node" ] || others+=("${address[$other]}"); done
  local dds
  if [ "$discovery" = peers ]; then
    dds="{domain_id: $domain, transport: udp, interfaces: [${address[$node]}], peers: [${others[0]}, ${others[1]}], $histories}"
  else
    dds="{domain_id: $domain, transport: xml, profiles_file: '$profile', $histories}"
  fi
  cat >"$work/$node.yaml" <<EOF
card:
  lines: 100
  clock_hz: 20e6
  rate_hz: $rate_hz
  duration_s: 3600
  errors: {cycle_deg: 3, pulse_width_deg: 7, phase_deg: 2, seed: 1}
  profile: {type: sine, amplitude_rad: pi/2, frequency_hz: 1}
axes: $axes
estimators:
  - {name: naive, type: naive_difference}
  - {name: ts_skip3, type: time_stamping, events: 5, order: 2, skip: 3}
dds: $dds
EOF
}
for node in "${nodes[@]}"; do config "$node"; done

in_ns() {
  local node=$1
  shift
  ip netns exec "$prefix-$node" "$@"
}

# How a node starts on its machine: the namespace's network and a /dev/shm of its own (in the
# mount namespace `ip netns exec` creates), as separate machines have. A shared /dev/shm would
# let Fast DDS's shared-memory transport discover and deliver past the network under test.
# `exec`, so that $! of `machine ... &` is the node itself and signals reach it.
machine=(sh -c 'mount -t tmpfs -o size=64m edgestamp-shm /dev/shm && exec "$@"' machine)

# A layer-3 check first: a broken set-up should say so, not look like a DDS bug.
if command -v ping >/dev/null; then
  for node in host ctl; do
    in_ns card ping -c 1 -W 2 "${address[$node]}" >/dev/null ||
      fail "no ping from card (${address[card]}) to $node (${address[$node]})"
  done
fi

started_ns=$(date +%s%N)
# The nodes' own time limits end them even if this shell is killed before its trap runs.
# Started by `ip netns exec` directly, not through a shell function: that would put a subshell
# between $! and the node, and signals would stop the subshell instead.
limit=$((seconds + 40))
if [ "$discovery" = server ]; then
  # The server itself, not the `fastdds discovery` wrapper: a signal to the wrapper leaves its
  # child running (a failed run left a fast-discovery-server behind).
  ip netns exec "$prefix-host" "${machine[@]}" fast-discovery-server -i 0 -l "${address[host]}" -p 11811 >"$work/server.out" 2>"$work/server.err" &
  pids+=($!)
  sleep 0.5
  kill -0 "${pids[-1]}" 2>/dev/null || fail "the discovery server did not start"
fi
ip netns exec "$prefix-ctl" "${machine[@]}" "$cli" echo "$work/ctl.yaml" --seconds "$limit" >"$work/echo.out" 2>"$work/echo.err" &
echo_pid=$!
pids+=("$echo_pid")
ip netns exec "$prefix-host" "${machine[@]}" "$cli" host "$work/host.yaml" --plugin "$plugin" --seconds "$limit" \
  >"$work/host.out" 2>"$work/host.err" &
host_pid=$!
pids+=("$host_pid")
# The card waits for the host's reader; nothing tells it that the subscriber has matched the
# host's writer, so give discovery the time it takes: usually well under a second on a bridge,
# once 1.9 s on this 2-core machine under load.
sleep 3
card_rc=0
in_ns card "${machine[@]}" "$cli" card "$work/card.yaml" --seconds "$seconds" --wait-for-readers 1 \
  >"$work/card.out" 2>"$work/card.err" || card_rc=$?
[ $card_rc -eq 0 ] || fail "card exited with $card_rc"
# The last estimates are in flight for a moment; then stop both as an operator would.
sleep 0.5
kill -INT "$host_pid"
kill -TERM "$echo_pid"
host_rc=0
wait "$host_pid" || host_rc=$?
echo_rc=0
wait "$echo_pid" || echo_rc=$?
[ $host_rc -eq 0 ] || fail "host exited with $host_rc"
[ $echo_rc -eq 0 ] || fail "echo exited with $echo_rc"
elapsed_ms=$((($(date +%s%N) - started_ns) / 1000000))

card_report=$(grep '^card:' "$work/card.err" || true)
host_report=$(grep '^host:' "$work/host.err" || true)
echo "$card_report"
echo "$host_report"
batches=$((axes * periods))
grep -q "^card: $periods periods, $batches batches, .* 0 write failures" <<<"$card_report" ||
  fail "the card did not publish $batches batches"
grep -q "^host: $batches batches, $((batches * estimators)) estimates, 0 invalid, 0 missing, 0 duplicate, 0 out of order" <<<"$host_report" ||
  fail "the host did not estimate every batch exactly once"

# Every estimate at the subscriber. STALE lines are the host's republished last estimates
# (a deadline missed, e.g. when the card stops): not new samples, not in the sequence.
if ! awk -v n="$periods" -v streams=$((axes * estimators)) '
  $1 != "axis" { next }
  /STALE/ { stale++; next }
  {
    key = "axis " $2 " " $3
    expected = (key in next_seq) ? next_seq[key] : 0
    if ($5 != expected && !(key in first_error)) first_error[key] = "seq " $5 " where " expected " was due"
    next_seq[key] = $5 + 1
    count[key]++
  }
  END {
    ok = 1
    for (key in count) {
      keys++
      line = sprintf("%-18s %6d estimates", key, count[key])
      if (key in first_error) { line = line ", " first_error[key]; ok = 0 }
      else if (count[key] != n || next_seq[key] != n) { line = line sprintf(", expected %d", n); ok = 0 }
      else line = line sprintf(", seq 0..%d in order", n - 1)
      print line
    }
    printf "%d STALE estimates ignored\n", stale
    if (keys != streams) { printf "%d axis/estimator streams, expected %d\n", keys, streams; ok = 0 }
    exit (ok ? 0 : 1)
  }' "$work/echo.out"; then
  fail "the subscriber in the controller namespace did not get every estimate in order"
fi

# The estimates crossed the bridge: the controller's only link carried at least their payload
# (an Estimate is 112 bytes before RTPS and UDP headers).
rx=$(in_ns ctl cat /sys/class/net/eth0/statistics/rx_bytes)
for node in "${nodes[@]}"; do
  echo "$node ${address[$node]}: eth0 rx $(in_ns "$node" cat /sys/class/net/eth0/statistics/rx_bytes) B, tx $(in_ns "$node" cat /sys/class/net/eth0/statistics/tx_bytes) B"
done
[ "$rx" -ge $((batches * estimators * 112)) ] || fail "the controller received only $rx bytes on eth0"
echo "multi_host ($discovery): $periods periods x $axes axes x $estimators estimators across 3 namespaces in $((elapsed_ms / 1000)).$(printf %03d $((elapsed_ms % 1000))) s: every estimate arrived in order"
