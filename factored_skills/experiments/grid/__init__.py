"""The grid suite's experiments: the initial experiments (§4.3), grouping and the local view (§4.4.1,
App. B), redundant and noisy variables (§4.5), each one module, with the transfer loop, layouts and report
they share."""
