// Forwarding header: `forage submit` and `forage status` now live in src/cluster/. Kept
// only until src/run/main.cc (its last user) includes the cluster headers itself.
#pragma once

#include "cluster/batch_script.h"
#include "cluster/process.h"
#include "cluster/status.h"
#include "cluster/submit.h"
