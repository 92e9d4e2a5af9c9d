# The controller machine (10.77.0.3) of a three-machine plant: card 10.77.0.1, host 10.77.0.2,
# controller 10.77.0.3 (examples/deployment/netns_lab.sh builds this network on one box).
# The three files differ only in dds.interfaces and dds.peers. docs/deployment.md
card:
  type: simulated
  lines: 100
  clock_hz: 20e6
  rate_hz: 1000
  duration_s: 3600
  errors: {cycle_deg: 3, pulse_width_deg: 7, phase_deg: 2, seed: 1}
  profile: {type: sine, amplitude_rad: pi/2, frequency_hz: 1}
axes: 2

estimators:
  - {name: naive, type: naive_difference}
  - {name: ts_skip3, type: time_stamping, events: 5, order: 2, skip: 3}

dds:
  domain_id: 42
  transport: udp
  interfaces: [10.77.0.3]  # this machine's address on the plant network
  peers: [10.77.0.1, 10.77.0.2]  # the other machines: unicast initial peers, no multicast
  # Or through a discovery server (fastdds discovery -i 0 -l 10.77.0.2 -p 11811):
  # transport: xml
  # profiles_file: discovery_server_client.xml   # relative to this file
  events:    {reliability: reliable, depth: 16, deadline_periods: 0, lease_s: 0.5}
  estimates: {reliability: reliable, depth: 16, deadline_periods: 0, lease_s: 0.5}
  stale_after_periods: 2  # host: republish a silent card's axes flagged STALE (0: never)
