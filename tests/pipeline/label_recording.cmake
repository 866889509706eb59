# actseq label's pipeline (no SUMO): streamed labels and summary against the in-memory labeler.
actseq_test(test_pipeline_label_recording SOURCES test_label_recording.cpp DEPS actseq::pipeline actseq_labeler_fixtures)
