#pragma once
// Many orbits at once: a cases file (CSV, one orbit per row, schema in docs/batch.md) evaluated
// row by row with qbal::evaluate on worker threads, or, in optimize mode, each row solved as a
// problem by qbal::optimize; results in input order. A bad row gets the reason it was refused
// (field, value, what is allowed) and never stops or spoils the others. The file is processed in
// blocks, so memory stays bounded however many rows it has.
// The three parts: the cases reader (batch_cases.hpp), the runner (batch_runner.hpp) and the
// summary a report shows (batch_summary.hpp).
#include "qbal/batch_cases.hpp"
#include "qbal/batch_runner.hpp"
#include "qbal/batch_summary.hpp"
