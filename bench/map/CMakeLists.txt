vantage_bench(vantage_bench_map SOURCES bench_partial_model.cpp DEPS vantage::map)
