#pragma once
/// @file
/// The experiment module in one include: loadExperiment (spec.h), runExperiment (runner.h),
/// writeResults (results.h), writeReport (report.h), the Slurm executor (slurm.h).

#include "vantage/experiment/report.h"
#include "vantage/experiment/results.h"
#include "vantage/experiment/runner.h"
#include "vantage/experiment/slurm.h"
#include "vantage/experiment/spec.h"
