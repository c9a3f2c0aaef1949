#pragma once
/// @file
/// The experiment module in one include: loadExperiment (spec.h), runExperiment (runner.h),
/// writeResults (results.h), writeReport (report.h).

#include "experiment/report.h"
#include "experiment/results.h"
#include "experiment/runner.h"
#include "experiment/spec.h"
