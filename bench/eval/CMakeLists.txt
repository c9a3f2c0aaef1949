vantage_bench(vantage_bench_eval SOURCES bench_coverage.cpp DEPS vantage::eval)
