# Sourced by the scripts that start DDS processes: take_domain picks a DDS domain of this run's
# own in [10, 229] and holds it (an flock on $MADER_DOMAIN_LOCKS/D.lock, default
# ${TMPDIR:-/tmp}/mader-dds-domains) for as long as the calling shell lives, so that runs started
# side by side on one machine never see each other's messages. Sets $domain; returns 1 (with
# $domain empty) when every domain is taken, or when the lock folder cannot be made.
take_domain() {
  local lock_dir="${MADER_DOMAIN_LOCKS:-${TMPDIR:-/tmp}/mader-dds-domains}" k d
  domain=""
  mkdir -p "$lock_dir" 2>/dev/null || return 1
  for ((k = 0; k < 220; ++k)); do
    d=$(( ($$ + k) % 220 + 10 ))
    exec {domain_fd}>>"$lock_dir/$d.lock"
    if flock -n "$domain_fd"; then domain=$d; return 0; fi
    exec {domain_fd}>&-
  done
  return 1
}
