#!/usr/bin/env bash
# Serve the app from N Streamlit processes behind Debian's nginx with sticky sessions:
#   deploy/serve.sh N        (e.g. deploy/serve.sh 4; README, "Serving a class")
# Environment: HOST (default 127.0.0.1; 0.0.0.0 for a class network), PORT (nginx's, default
# 8080), the replicas listen on 127.0.0.1 at PORT+1 ... PORT+N; PYTHON (default python3, with
# requirements.txt installed); RUN_DIR (nginx's config, logs and the replicas' pid files; default
# a new temporary folder).  Runs in the foreground until stopped (Ctrl-C, SIGTERM), and starts a
# replica again when it dies: its browsers reconnect, the others never notice.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
cd "$here/.."

usage() { echo "usage: deploy/serve.sh N   (N Streamlit replicas behind nginx, 1-64)" >&2; exit 2; }
[ $# -eq 1 ] && [[ "$1" =~ ^[0-9]+$ ]] && [ "$1" -ge 1 ] && [ "$1" -le 64 ] || usage
n="$1"
host="${HOST:-127.0.0.1}"
port="${PORT:-8080}"
python="${PYTHON:-python3}"
nginx="$(command -v nginx || echo /usr/sbin/nginx)"
[ -x "$nginx" ] || { echo "error: nginx is not installed (apt-get install nginx)" >&2; exit 2; }
run="${RUN_DIR:-$(mktemp -d -t rlcore-serve.XXXXXX)}"
mkdir -p "$run"/tmp/{body,proxy,fastcgi,uwsgi,scgi}
chmod 755 "$run"
# One cookie secret for every replica: a browser that fails over to another keeps a valid XSRF cookie.
secret="$("$python" -c 'import secrets; print(secrets.token_hex(32))')"

user_line=""
if [ "$(id -u)" = 0 ]; then            # nginx's workers drop root; they need its temp folders
  user_line="user www-data;"
  chown -R www-data "$run/tmp"
fi
upstreams=""
for i in $(seq 1 "$n"); do
  upstreams+="        server 127.0.0.1:$((port + i)) max_fails=1 fail_timeout=2s;"$'\n'
done
sed -e "s|@RUN@|$run|g" -e "s|@HOST@|$host|g" -e "s|@PORT@|$port|g" -e "s|@USER@|$user_line|" \
    deploy/nginx.conf.in | awk -v ups="$upstreams" '{ if ($0 == "@UPSTREAMS@") printf "%s", ups; else print }' \
    >"$run/nginx.conf"

start_replica() {   # $1: replica number
  STREAMLIT_SERVER_COOKIE_SECRET="$secret" "$python" -m streamlit run app.py --server.headless true \
      --server.address 127.0.0.1 --server.port $((port + $1)) --browser.gatherUsageStats false \
      >>"$run/replica-$1.log" 2>&1 &
  echo $! >"$run/replica-$1.pid"
}

stopping=0
stop() {
  stopping=1
  [ -f "$run/nginx.pid" ] && kill "$(cat "$run/nginx.pid")" 2>/dev/null || true
  for i in $(seq 1 "$n"); do
    [ -f "$run/replica-$i.pid" ] && kill "$(cat "$run/replica-$i.pid")" 2>/dev/null || true
  done
  wait 2>/dev/null || true
  exit 0
}
trap stop INT TERM

for i in $(seq 1 "$n"); do start_replica "$i"; done
healthy() {   # $1: URL of a health check, $2: the pid that must answer it; waits up to 90 s
  "$python" - "$1" "$2" <<'PY'
import os, sys, time, urllib.request
for _ in range(360):
    try:
        urllib.request.urlopen(sys.argv[1], timeout=2)
        sys.exit(0)
    except OSError:
        try:
            os.kill(int(sys.argv[2]), 0)
        except ProcessLookupError:
            sys.exit(1)
        time.sleep(0.25)
sys.exit(1)
PY
}
for i in $(seq 1 "$n"); do
  healthy "http://127.0.0.1:$((port + i))/_stcore/health" "$(cat "$run/replica-$i.pid")" \
    || { echo "error: replica $i did not start (log: $run/replica-$i.log)" >&2; stop; }
done
"$nginx" -t -q -p "$run" -e "$run/error.log" -c "$run/nginx.conf"
"$nginx" -p "$run" -e "$run/error.log" -c "$run/nginx.conf"
echo "serving the app on http://$host:$port with $n replicas (config, logs, pids: $run)"

while [ "$stopping" = 0 ]; do          # a replica that died is started again
  for i in $(seq 1 "$n"); do
    if ! kill -0 "$(cat "$run/replica-$i.pid")" 2>/dev/null; then
      echo "replica $i stopped; starting it again" >&2
      start_replica "$i"
    fi
  done
  sleep 1 &
  wait $! || true
done
