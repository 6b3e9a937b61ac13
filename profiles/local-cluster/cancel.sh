#!/usr/bin/env bash
# Cancel submitted jobs: SIGTERM to each job's process group (its id is the group's leader).
for id in "$@"; do kill -TERM -- "-$id" 2> /dev/null || true; done
