#!/usr/bin/env bash
# The Python package's checks, run by `bash scripts/qbal.sh test` after the C++ suite: pytest with
# Debian's python3 against BUILD/python and BUILD/qbal (the notebook and the pip install into a
# venv are tests too). pytest's exit status 5 (no tests collected) counts as a failure.
#   bash tests/python/run.sh BUILD_DIR
set -euo pipefail
build=$(cd "${1:?usage: run.sh BUILD_DIR}" && pwd)
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
status=0
QBAL_BUILD_DIR="$build" PYTHONPATH="$build/python" PYTHONNOUSERSITE=1 \
  /usr/bin/python3 -m pytest -q -p no:cacheprovider "$here/tests/python" || status=$?
if [ "$status" -eq 5 ]; then
  echo "tests/python: pytest collected no tests" >&2
  exit 1
fi
exit "$status"
