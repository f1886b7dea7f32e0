import json, os, numpy as np, requests

url = os.environ.get("MULTIBODY_URL", "http://localhost:8080") + "/v1/two-view"
data = json.load(open("examples/hopkins155_cars1_two_view.json"))  # Hopkins155 cars1, first and last frame
x1, x2 = np.array(data["x1"]), np.array(data["x2"])  # (N, 2) pixel correspondences
body = {"x1": x1.tolist(), "x2": x2.tolist(), "motions": 2, "image_sizes": [[640, 480], [640, 480]]}
out = requests.post(url, json=body, timeout=60).json()
labels, F = np.array(out["labels"]), np.array(out["fundamental_matrices"])  # (N,), (n, 3, 3)
print(out["motions"], "motions, points per motion:", np.bincount(labels[labels >= 0]), "F:", F.shape)
print(np.array2string(F[0], precision=3, floatmode="maxprec_equal"))
open("segmentation.svg", "w").write(requests.post(url, json=body, headers={"Accept": "image/svg+xml"}, timeout=60).text)
