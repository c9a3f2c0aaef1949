vantage_bench(vantage_bench_robot SOURCES bench_robot.cpp DEPS vantage::robot vantage::sim)
