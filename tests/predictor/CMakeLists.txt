# Tests of actseq::predictor (also in the sanitizer build) and, with LibTorch, of actseq::predictor_torch.
