vantage_bench(vantage_bench_sim SOURCES bench_sim.cpp DEPS vantage::sim TBB::tbb)
