#!/usr/bin/env bash
# The main job, in the project's own virtual environment.
# Until the paper study report lands: the model, the planner on the paper's three cases,
# and a standing simulation of the VH under the whole-body controller.
source "$(dirname "$0")/_venv.sh"
pushrec model info
pushrec plan --env env2 --com 0,0.11,0.86 --com-vel 0.01,0.83,0       # Table III state
pushrec plan --env env1 --com 0,0.01,0.86 --com-vel 0.01,-0.58,0.02   # Table IV state
pushrec plan --env env1 --com -0.02,0.08,0.86 --com-vel -0.32,0.49,0.06  # Table V state
pushrec run studies/examples/standing.toml
