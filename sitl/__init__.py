"""Software-in-the-loop simulator of the paper's fully actuated AUV."""
