# fuzz_arrays: a (1, 2) big-endian float64 array with strides (-16, 8) gives another result than its float64 copy.
import numpy as np, pyoptc, pyoptc.models
m = pyoptc.Model.from_urdf(pyoptc.models.path("two_link_arm"))
q = np.array([[0.0, 0.0], [-0.3, -0.2]], ">f8")[::-1][:1]
print(pyoptc.gravity(m, q), "expected", pyoptc.gravity(m, np.array(q, dtype=np.float64)))
