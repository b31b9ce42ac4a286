#!/usr/bin/env bash
# The main job, in the project's own virtual environment.
# Until the paper study lands: the model summary, then a standing simulation on env1.
source "$(dirname "$0")/_venv.sh"
pushrec model info
pushrec model env env2
pushrec model stand --env env1 --duration 2.0
