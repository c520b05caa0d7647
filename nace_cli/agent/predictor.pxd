cdef class Prediction:
    cdef public object cells, anchors, inventory, certainty, reward, objective, best, changed
    cdef public object desired, avoided, plain, key, allowed
