//! The paper checked against itself: every derived number recomputed from the inputs it prints.
