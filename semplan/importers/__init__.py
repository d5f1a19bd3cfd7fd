"""Other tools' projects as semplan's files (``semplan import ...``): LTLMoP's structured-English projects."""
