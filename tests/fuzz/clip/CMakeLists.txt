# fuzz_clip: the clip reader, recovery and exports on arbitrary bytes. Seeds in corpus/ are real clips
# (complete, unfinished, cut mid-chunk, bit-flipped, footer-less, preamble only) written by ClipWriter, and the
# first 4 KiB of a graspctl session take (header, the glove's start-up copies, then cut mid-chunk).
graspd_fuzz_target(fuzz_clip SOURCES fuzz_clip.cpp DEPS graspd::recorder)
