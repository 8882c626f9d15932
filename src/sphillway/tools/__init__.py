"""Developer tools: the benchmark and the CPU/CUDA backend comparison."""
