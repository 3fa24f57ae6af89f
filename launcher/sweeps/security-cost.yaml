# What DDS Security costs (docs/security.md, "Cost"), secure against plain: the round trip of a
# 10-segment trajectory (1 kB) between two mader-rtt processes at 200 Hz, 2000 times, plain,
# signed (governance data_protection_kind SIGN) and encrypted (ENCRYPT, what swap.sh --secure
# uses); and the 10-agent swap plain and with --secure. About 3 minutes.
# Run: launcher/mader sweep security-cost [--only rtt-*]
sweep: security-cost
title: What DDS Security costs
runs: 1
about: |
  Credentials by launcher/mader credentials (ENCRYPT: swap.sh's, build/security; SIGN:
  build/security-sign). Round trips on DDS domain 230 (held by a lock; swap.sh's runs take
  10..229). The swap's run CPU is that of every process swap.sh starts (user + system).
tables:
  - title: Round trip of a 1 kB trajectory, 200 Hz (µs)
    columns: rtt
    cells:
      - {name: rtt-plain, program: rtt, args: --count 2000 --protection plain}
      - {name: rtt-sign, program: rtt, args: --count 2000 --protection sign}
      - {name: rtt-encrypt, program: rtt, args: --count 2000 --protection encrypt}
  - title: 10-agent swap (circle, radius 10, seed 1, rate 1)
    columns: cost-swap
    cells:
      - {name: swap-plain, args: --agents 10 --formation circle --radius 10 --seed 1 --rate 1}
      - {name: swap-secure, args: --agents 10 --formation circle --radius 10 --seed 1 --rate 1 --secure}
