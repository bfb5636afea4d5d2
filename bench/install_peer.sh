#!/usr/bin/env bash
# install_peer.sh -- install the LIGGGHTS peer and the tools the benchmark needs,
# only when missing (idempotent; safe to re-run).
#
#   liggghts       Debian package `liggghts` (LIGGGHTS-PUBLIC 3.8)
#   mpirun         Debian package `openmpi-bin` (for the optional 2-rank runs)
#   /usr/bin/time  Debian package `time` (GNU time, for `-v`: wall time and peak RSS)
#   numpy          Debian package `python3-numpy`, for the system python
#                  /usr/bin/python3 that the scripts call (a pyenv/venv python3 earlier
#                  in PATH may lack numpy; the scripts use $PYTHON, default
#                  /usr/bin/python3 when it has numpy).
#
# Needs root (apt-get). Exits 0 when everything is present.
set -euo pipefail

need=()
command -v liggghts >/dev/null 2>&1 || need+=(liggghts)
command -v mpirun   >/dev/null 2>&1 || need+=(openmpi-bin)
[ -x /usr/bin/time ] || need+=(time)
if ! /usr/bin/python3 -c 'import numpy' >/dev/null 2>&1; then
  need+=(python3-numpy)
fi

if [ "${#need[@]}" -eq 0 ]; then
  echo "install_peer: everything present"
else
  echo "install_peer: installing ${need[*]}"
  SUDO=""
  [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -q
  $SUDO apt-get install -y -q --no-install-recommends "${need[@]}"
fi

echo "liggghts : $(command -v liggghts) ($(dpkg-query -W -f='${Version}' liggghts 2>/dev/null || echo '?'))"
echo "mpirun   : $(command -v mpirun || echo missing)"
echo "time     : $( [ -x /usr/bin/time ] && echo /usr/bin/time || echo missing)"
echo "numpy    : $(/usr/bin/python3 -c 'import numpy; print(numpy.__version__)')"
