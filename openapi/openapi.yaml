openapi: 3.1.0
info:
  title: multibody
  version: 0.1.0
  summary: Multibody structure from motion over HTTP.
  description: |
    Given point correspondences between two perspective views of a scene in which n rigid bodies move
    independently, find n, label every point with its motion and return each motion's fundamental matrix
    (two views) or its projective cameras (many frames).
    All coordinates are pixels. A fundamental matrix F satisfies x2^T F x1 = 0 for homogeneous pixel points,
    is rank 2, has unit Frobenius norm and its largest-magnitude entry positive. Labels are 0..n-1 numbered
    by first appearance (point 0 has label 0).

    The solve endpoints answer JSON by default (no Accept header, `*/*`, `application/json`,
    `application/*`) and an SVG picture of the segmentation when the Accept header prefers
    `image/svg+xml` (or `image/*`). The highest q-value wins; on a tie the more specific media range,
    then JSON. An Accept header that admits neither is 406 `not_acceptable`.

    Every non-2xx response has the JSON body `{"error": {"code", "message", "path"?}}`; the status of each
    code is fixed (see `ErrorCode`). When the service runs with an API token, `/v1/*` requires
    `Authorization: Bearer <token>`; health, readiness, metrics and this document stay open.
  license:
    name: MIT
    identifier: MIT
servers:
  - url: http://localhost:8080
tags:
  - name: solve
    description: The solvers.
  - name: operations
    description: Health, readiness, metrics and this document.
paths:
  /v1/two-view:
    post:
      tags: [solve]
      operationId: twoView
      summary: Segment two-view correspondences into rigid motions (multibody 8-point algorithm).
      security:
        - {}
        - bearerAuth: []
      requestBody:
        required: true
        content:
          application/json:
            schema:
              $ref: '#/components/schemas/TwoViewRequest'
            examples:
              one_motion:
                summary: 12 exact correspondences of one rigid motion; the number of motions is estimated.
                # one_motion request (examples/regenerate.sh posts the next line)
                value: {"x1": [[382.84638188710653, 130.17643746598625], [381.92774585915123, 94.31110461766174], [397.12309138888554, 147.52901999218008], [393.1698599676998, 94.87542881443203], [380.46214548785497, 182.6949982282213], [317.1113801936643, 169.00188644647693], [409.4630147384641, 159.8498053033919], [385.1088951911343, 147.59508183308844], [379.53930660663104, 79.22926772748605], [301.9141470094036, 112.35614277899732], [335.5379526620239, 70.49359202060776], [401.0023353489163, 149.39103321160542]], "x2": [[405.324064451054, 148.67244819942783], [398.18343250498407, 112.84473217770385], [424.9883990371027, 165.49446464603994], [409.8706071483536, 113.0895979893365], [399.0701953081797, 203.88578064513064], [340.9492377090596, 190.82670630514815], [426.2561126174756, 179.5169448863118], [411.99972615035466, 166.03773490209082], [400.00341615774335, 96.46186803851982], [328.97711316231477, 130.9009682018114], [346.60711153242545, 90.47140329735754], [428.8824752044642, 167.3288344191843]], "options": {}}
              two_motions:
                summary: 300 exact correspondences of two motions (150 each), motions given.
                externalValue: ../examples/two_view.json
              hopkins155_cars1:
                summary: A real sequence, Hopkins155 cars1 (2 motions, 307 points), first and last frame.
                externalValue: ../examples/hopkins155_cars1_two_view.json
      responses:
        '200':
          description: The segmentation.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/TwoViewResponse'
              examples:
                one_motion:
                  summary: The response to the `one_motion` request (timings vary).
                  # one_motion response (examples/regenerate.sh rewrites the next line)
                  value: {"motions":1,"labels":[0,0,0,0,0,0,0,0,0,0,0,0],"fundamental_matrices":[[[-4.802402415566781e-6,0.0001025751538562193,-0.02784839989290081],[-0.00011161112647970591,5.7034130973674665e-6,-0.05335079143309912],[0.032488846484349146,0.05654240885901603,0.996055002244909]]],"epipoles":[{"view1":[0.8811061301241447,-0.4729147923084725,-0.0018938514957389484],"view2":[0.8744323425465669,-0.4851450450363826,-0.0015373955801273316]}],"multibody":{"matrix":[[-0.0011212111636092052,0.02394809881811042,-0.12126721188382247],[-0.02605771656831883,0.0013315690527541996,-0.6922602429272435],[0.10200164161579546,0.7031384600158008,-0.00253856616151657]],"T1":[[0.03149324721823656,0.0,-11.718653709280142],[0.0,0.03149324721823656,-4.0350822686044125],[0.0,0.0,1.0]],"T2":[[0.030814262985698462,0.0,-12.12313194947284],[0.0,0.030814262985698462,-4.533629287375886],[0.0,0.0,1.0]]},"residuals_px":[3.320608976555345e-13,4.331462356138415e-13,1.5594463121259886e-12,3.7761194502484e-13,9.563540828526218e-13,8.016666840470485e-13,1.2254713566879247e-12,1.3000472484427924e-12,3.5564544299382485e-13,9.173102089658203e-13,6.681143758038168e-13,1.5283801680917663e-12],"model_selection":{"estimated":true,"criterion":"score","scores":[{"motions":1,"log10_nfa":-56.61282748667736,"inliers":12,"rank_gap":0.0,"rank":8,"support":1.0,"log10_nfa_alone":-62.280609473158805,"consensus_alone":12,"score":-459.7543434238645}],"weak_motions":[]},"refinement":{"iterations":0,"initial_cost_px2":1.0316886818547176e-21,"final_cost_px2":1.0316886818547176e-21,"labelled_cost_px2":9.459202916588409e-25},"outliers":{"count":0,"thresholds_px":[1.405386199392567e-8],"noise_px":1e-9},"start":"algebraic","timings_ms":{"total":0.5393600000000001}}
                two_motions:
                  summary: The response to the `two_motions` request (timings vary).
                  externalValue: ../examples/two_view.response.json
                hopkins155_cars1:
                  summary: The response to the `hopkins155_cars1` request (timings vary).
                  externalValue: ../examples/hopkins155_cars1_two_view.response.json
            image/svg+xml:
              schema:
                type: string
                description: |
                  With `Accept: image/svg+xml`: both images side by side, each point coloured by its motion
                  (outliers grey), a few epipolar lines per motion, each motion's epipole where it lies in
                  view, and a legend with per-motion point counts and median Sampson residuals. Same request,
                  same bytes.
        '400': {$ref: '#/components/responses/MalformedJson'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '405': {$ref: '#/components/responses/MethodNotAllowed'}
        '406': {$ref: '#/components/responses/NotAcceptable'}
        '408': {$ref: '#/components/responses/RequestTimeout'}
        '413': {$ref: '#/components/responses/PayloadTooLarge'}
        '415': {$ref: '#/components/responses/UnsupportedMediaType'}
        '422': {$ref: '#/components/responses/Unprocessable'}
        '500': {$ref: '#/components/responses/Internal'}
        '503': {$ref: '#/components/responses/Overloaded'}
        '504': {$ref: '#/components/responses/DeadlineExceeded'}
  /v1/multi-frame:
    post:
      tags: [solve]
      operationId: multiFrame
      summary: Segment point trajectories over many frames into rigid motions (projective factorisation).
      security:
        - {}
        - bearerAuth: []
      requestBody:
        required: true
        content:
          application/json:
            schema:
              $ref: '#/components/schemas/MultiFrameRequest'
            examples:
              two_motions:
                summary: 8 frames of 120 exact trajectories of two motions (60 each), motions given.
                externalValue: ../examples/multi_frame.json
              hopkins155_cars1:
                summary: A real sequence, Hopkins155 cars1 (2 motions, 20 frames, 307 points).
                externalValue: ../examples/hopkins155_cars1_multi_frame.json
              kt3dmoseg_seq028_clip01:
                summary: Real tracks with null entries, KT3DMoSeg Seq028_Clip01 (2 motions, 15 frames, 242 tracks, 41% missing); no method given, so fused-lsa.
                externalValue: ../examples/kt3dmoseg_seq028_clip01_multi_frame.json
      responses:
        '200':
          description: The segmentation and per-motion reconstruction.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/MultiFrameResponse'
              examples:
                two_motions:
                  summary: The response to the `two_motions` request (timings vary).
                  externalValue: ../examples/multi_frame.response.json
                hopkins155_cars1:
                  summary: The response to the `hopkins155_cars1` request (timings vary).
                  externalValue: ../examples/hopkins155_cars1_multi_frame.response.json
                kt3dmoseg_seq028_clip01:
                  summary: The response to the `kt3dmoseg_seq028_clip01` request (timings vary).
                  externalValue: ../examples/kt3dmoseg_seq028_clip01_multi_frame.response.json
            image/svg+xml:
              schema:
                type: string
                description: |
                  With `Accept: image/svg+xml`: every trajectory over the first frame, coloured by its motion,
                  a dot at its frame-0 position, and a legend with per-motion point counts, rank-4 residuals
                  and median Sampson residuals from the first to the last frame. Same request, same bytes.
        '400': {$ref: '#/components/responses/MalformedJson'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '405': {$ref: '#/components/responses/MethodNotAllowed'}
        '406': {$ref: '#/components/responses/NotAcceptable'}
        '408': {$ref: '#/components/responses/RequestTimeout'}
        '413': {$ref: '#/components/responses/PayloadTooLarge'}
        '415': {$ref: '#/components/responses/UnsupportedMediaType'}
        '422': {$ref: '#/components/responses/Unprocessable'}
        '500': {$ref: '#/components/responses/Internal'}
        '503': {$ref: '#/components/responses/Overloaded'}
        '504': {$ref: '#/components/responses/DeadlineExceeded'}
  /healthz:
    get:
      tags: [operations]
      operationId: healthz
      summary: "Liveness: the process is up."
      responses:
        '200':
          description: Alive.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Status'
              example: {"status": "ok"}
  /readyz:
    get:
      tags: [operations]
      operationId: readyz
      summary: "Readiness: the solve queue has room for another request."
      responses:
        '200':
          description: Ready.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Status'
              example: {"status": "ready"}
        '503': {$ref: '#/components/responses/Overloaded'}
  /metrics:
    get:
      tags: [operations]
      operationId: metrics
      summary: Prometheus metrics (text exposition format 0.0.4).
      description: |
        `multibody_http_requests_total` and the histogram `multibody_http_request_duration_seconds`, both by
        method, route template and status; gauges `multibody_solves_in_flight` and
        `multibody_solve_queue_depth`.
      responses:
        '200':
          description: The metrics.
          content:
            text/plain:
              schema:
                type: string
  /openapi.yaml:
    get:
      tags: [operations]
      operationId: openapi
      summary: This document.
      responses:
        '200':
          description: The OpenAPI 3.1 document the service was built with.
          content:
            application/yaml:
              schema:
                description: An OpenAPI 3.1 document.
                type: object
                required: [openapi, info, paths]
components:
  securitySchemes:
    bearerAuth:
      type: http
      scheme: bearer
      description: Required on /v1/* only when the service runs with --api-token / MULTIBODY_API_TOKEN.
  schemas:
    Point:
      description: A pixel position [x, y].
      type: array
      items: {type: number}
      minItems: 2
      maxItems: 2
    Points:
      type: array
      items: {$ref: '#/components/schemas/Point'}
    TrackPoint:
      description: A pixel position [x, y], or null where the track is not seen in this frame.
      type: [array, 'null']
      items: {type: number}
      minItems: 2
      maxItems: 2
    TrackFrame:
      description: One frame of a multi-frame request, one entry per track.
      type: array
      items: {$ref: '#/components/schemas/TrackPoint'}
    ImageSize:
      description: An image's [width, height] in pixels (finite, positive). Used only for the SVG picture; the solve ignores it.
      type: array
      items: {type: number, exclusiveMinimum: 0}
      minItems: 2
      maxItems: 2
    Matrix3:
      description: A 3x3 matrix as three rows.
      type: array
      items:
        type: array
        items: {type: number}
        minItems: 3
        maxItems: 3
      minItems: 3
      maxItems: 3
    Vector3:
      type: array
      items: {type: number}
      minItems: 3
      maxItems: 3
    TwoViewRequest:
      type: object
      additionalProperties: false
      required: [x1, x2]
      properties:
        x1:
          description: Points in view 1 (at least one; at most the service's max points).
          $ref: '#/components/schemas/Points'
        x2:
          description: The corresponding points in view 2; same length as x1.
          $ref: '#/components/schemas/Points'
        motions:
          description: The number of motions; omitted, it is estimated in 1..=max_motions.
          type: integer
          minimum: 1
          maximum: 5
        options:
          $ref: '#/components/schemas/TwoViewOptions'
        intrinsics:
          description: Calibrated cameras - with them each motion's essential matrix is refined on the essential manifold and returned in essential_matrices, and fundamental_matrices are K2^-T E K1^-1.
          type: object
          additionalProperties: false
          required: [K1, K2]
          properties:
            K1:
              description: Upper-triangular calibration matrix of view 1 (positive focal lengths, K[2][2] > 0).
              $ref: '#/components/schemas/Matrix3'
            K2:
              $ref: '#/components/schemas/Matrix3'
        image_sizes:
          description: "[[w, h], [w, h]]: the sizes of image 1 and image 2, for the SVG picture (Accept image/svg+xml); without them the picture frames the points' bounding box."
          type: array
          items: {$ref: '#/components/schemas/ImageSize'}
          minItems: 2
          maxItems: 2
    TwoViewOptions:
      type: object
      additionalProperties: false
      properties:
        max_motions:
          description: Largest number of motions tried when `motions` is omitted (default 4, capped by what the number of points supports).
          type: integer
          minimum: 1
          maximum: 5
        transfer:
          description: How each point's epipolar line is obtained from the multibody F.
          type: string
          enum: [derivative, factorization]
          default: derivative
        seed:
          description: Seed of the solver's random choices.
          type: integer
          minimum: 0
          default: 0
        refine:
          description: Optimal refinement of the multibody Sampson error (Riemannian Levenberg-Marquardt), then relabelling with the spatial prior and per-motion refits.
          type: boolean
          default: true
        init:
          description: Start of the refinement - the closed form (algebraic; needs M_n^2 - 1 points), the robust sampling start (sampling; local and global 7-point samples, a sequential a-contrario search and a joint selection; needs 8 points per motion), or both keeping the better (auto; the closed form is skipped when there are too few points for it).
          type: string
          enum: [algebraic, sampling, auto]
          default: auto
        max_hypotheses:
          description: Most local-sample hypotheses for init sampling or auto (the global samples have their own adaptive budget).
          type: integer
          minimum: 1
          maximum: 10000
          default: 64
        smoothing:
          description: Weight of the spatial (Potts) prior on labels over the 8 nearest neighbours when refining; 0 labels each point by its nearest motion.
          type: number
          minimum: 0
          default: 1
        outlier_threshold_px:
          description: A fixed inlier threshold (pixels) for every motion instead of the one chosen from the data; points beyond it from every motion get label -1.
          type: number
          minimum: 1.0e-6
          maximum: 1.0e6
        reject_outliers:
          description: Label -1 the points no motion explains, at each motion's threshold chosen from the data (an inlier/outlier mixture of its distances started from the a-contrario scale) unless outlier_threshold_px is given. false - every point gets a motion and the fit is plain least squares (cannot be combined with outlier_threshold_px).
          type: boolean
          default: true
        motion_model:
          description: Which rigid motions the bodies may make - auto (the default; any rigid motion, and with motions given and no intrinsics, an answer that has a motion of fewer than 8 points of its own is replaced by the translational fit when that fit explains the points better - a lower GRIC, twice the negative log-likelihood plus ln(4N) per parameter, 7 per general F and 2 per translation - with no motion noisier than the general answer's noisiest; start is then translation), general (any rigid motion, never the translational fit) or translation (bodies that only translate, F_i = [e_i]x - cars and camera driving straight; a closed form from as few as M_n - 1 correspondences (5, 9, 14 for n = 2, 3, 4) made robust by least-median-of-squares sampling, which tolerates up to half the matches wrong; points farther than 3 robust sigmas, or outlier_threshold_px, from every motion get -1). translation needs motions and takes no intrinsics; init, refine, transfer, smoothing and max_hypotheses do not apply to it.
          type: string
          enum: [auto, general, translation]
          default: auto
    TwoViewResponse:
      type: object
      additionalProperties: false
      required: [motions, labels, fundamental_matrices, epipoles, multibody, residuals_px, model_selection, outliers, start, timings_ms]
      properties:
        motions:
          type: integer
          minimum: 1
          maximum: 5
        labels:
          description: Motion of each point, 0..n-1 by first appearance; -1 marks an outlier.
          type: array
          items: {type: integer, minimum: -1, maximum: 4}
        fundamental_matrices:
          description: Per-motion pixel F in label order.
          type: array
          items: {$ref: '#/components/schemas/Matrix3'}
          minItems: 1
          maxItems: 5
        essential_matrices:
          description: Per-motion essential matrices K2^T F K1 (unit norm, largest entry positive), only when intrinsics were given.
          type: array
          items: {$ref: '#/components/schemas/Matrix3'}
          minItems: 1
          maxItems: 5
        epipoles:
          type: array
          items: {$ref: '#/components/schemas/EpipolePair'}
          minItems: 1
          maxItems: 5
        multibody:
          $ref: '#/components/schemas/Multibody'
        residuals_px:
          description: Sampson distance (pixels) of each point to its own motion.
          type: array
          items: {type: number, minimum: 0}
        model_selection:
          $ref: '#/components/schemas/ModelSelection'
        refinement:
          $ref: '#/components/schemas/Refinement'
        outliers:
          $ref: '#/components/schemas/Outliers'
        start:
          description: The start the kept fit came from - algebraic (closed form), sampling, or translation (the robust closed form of bodies that only translate - motion_model translation, or auto where the data favour it).
          type: string
          enum: [algebraic, sampling, translation]
        timings_ms:
          $ref: '#/components/schemas/Timings'
    Outliers:
      description: What outlier rejection did.
      type: object
      additionalProperties: false
      required: [count, noise_px]
      properties:
        count:
          description: Points labelled -1.
          type: integer
          minimum: 0
        thresholds_px:
          description: Inlier threshold (pixels) of each motion, in label order - the given outlier_threshold_px, or the one chosen from the data for a point whose neighbourhood tells nothing (a point whose image neighbours agree with it gets a wider one, an isolated point a narrower); absent with reject_outliers false.
          type: array
          items: {type: number, minimum: 0}
          minItems: 1
          maxItems: 5
        noise_px:
          description: Robust noise level (pixels) of the inliers' Sampson distances to their motion.
          type: number
          minimum: 0
    EpipolePair:
      description: Unit homogeneous epipoles of one motion, pixels.
      type: object
      additionalProperties: false
      required: [view1, view2]
      properties:
        view1:
          description: F e1 = 0.
          $ref: '#/components/schemas/Vector3'
        view2:
          description: e2^T F = 0.
          $ref: '#/components/schemas/Vector3'
    Multibody:
      description: nu_n(T2 x2)^T M nu_n(T1 x1) = 0 with the scaled Veronese map and the Hartley normalisations T1, T2.
      type: object
      additionalProperties: false
      required: [matrix, T1, T2]
      properties:
        matrix:
          description: M (M_n x M_n rows, M_n = 3, 6, 10, 15, 21 for n = 1..5).
          type: array
          items:
            type: array
            items: {type: number}
          minItems: 3
          maxItems: 21
        T1: {$ref: '#/components/schemas/Matrix3'}
        T2: {$ref: '#/components/schemas/Matrix3'}
    ModelSelection:
      description: How n was chosen. Above 4000 correspondences n, the starts and their refinement are found on a seeded sample of 1000 of them, and every correspondence is labelled after; the scores (consensus, inliers, energies) are then the sample's, weak_motions counts every correspondence.
      type: object
      additionalProperties: false
      required: [estimated, criterion, scores, weak_motions]
      properties:
        estimated:
          description: True when the number of motions was estimated rather than given.
          type: boolean
        criterion:
          description: What decided - given; rank (a clean rank deficiency of L_n, exact data); score (the lowest score among the candidates whose robust fit has every motion meaningful a contrario - NFA below 1, at least 16 inliers - on the correspondences no other motion explains; one motion competes only when no candidate of more has a consensus there of at least 16 points for every motion).
          type: string
          enum: [given, rank, score]
        scores:
          type: array
          items: {$ref: '#/components/schemas/MotionScore'}
        margin:
          description: With criterion score - how much lower the chosen candidate's score is than the next eligible candidate's (twice a log-likelihood ratio - the larger, the surer the choice); absent when no other candidate was eligible or n was not chosen by score.
          type: number
          minimum: 0
        weak_motions:
          description: Motions (labels, ascending) with fewer than 8 inliers of their own - bodies the solver did not find, often beside two bodies that one fundamental matrix explains together, or a small body among many wrong matches; their fundamental matrices describe almost nothing. Empty when every motion is found.
          type: array
          items: {type: integer, minimum: 0, maximum: 4}
          maxItems: 5
    MotionScore:
      type: object
      additionalProperties: false
      required: [motions, inliers]
      properties:
        motions: {type: integer, minimum: 1, maximum: 5}
        log10_nfa:
          description: log10 of the number of false alarms of the n-th motion the sequential a-contrario search found (below 0 - meaningful); absent when the search found fewer than n meaningful motions, or ran not at all (`init` algebraic with `motions` given, or the closed form fitting the correspondences exactly, to rounding).
          type: number
        inliers:
          description: That motion's inliers at its a-contrario scale (0 when not found).
          type: integer
          minimum: 0
        rank_gap:
          description: sigma_min / sigma_next of the embedded data matrix L_n (near 0 - a clean fit); absent when there are too few points for the closed form.
          type: number
          minimum: 0
        rank:
          description: Rank of L_n read off its singular-value gaps (M_n^2 - 1 for a clean fit); absent as rank_gap.
          type: integer
          minimum: 0
        support:
          description: The smallest fraction of any motion's inliers that it alone explains in the robust fit of n motions (reported, no longer the criterion); absent when n was not fitted.
          type: number
          minimum: 0
          maximum: 1
        log10_nfa_alone:
          description: The largest, over the motions of the robust fit of n motions, log10 NFA of a motion on the correspondences no other motion explains (a candidate may be chosen below 0); absent when n was not fitted or a motion has fewer than 16 inliers (infinite).
          type: number
        consensus_alone:
          description: The smallest, over the motions of the robust fit of n motions, a-contrario consensus on the correspondences no other motion explains; absent when n was not fitted.
          type: integer
          minimum: 0
        score:
          description: The labelling energy of the candidate's answer (twice the negative log-likelihood of its labels, each motion at its own noise level, plus the spatial prior) plus one fundamental matrix's GRIC model cost (7 ln 4N) per motion; with criterion score the lowest eligible candidate is chosen. Absent when n was not fitted.
          type: number
    Refinement:
      description: What the optimal refinement did; absent when options.refine is false. Above 4000 correspondences the refinement ran on the sample n was chosen on (see ModelSelection), its costs are the sample's, and labelled_cost_px2 is over every correspondence after the per-motion refits.
      type: object
      additionalProperties: false
      required: [iterations, initial_cost_px2, final_cost_px2, labelled_cost_px2]
      properties:
        iterations:
          description: Accepted Levenberg-Marquardt steps.
          type: integer
          minimum: 0
        initial_cost_px2:
          description: Multibody Sampson cost before refinement, mean px^2 (robust when an outlier threshold is set).
          type: number
          minimum: 0
        final_cost_px2:
          description: The same after refinement (never larger).
          type: number
          minimum: 0
        labelled_cost_px2:
          description: After relabelling and per-motion refits - mean squared Sampson distance (px^2, robust with a threshold) of each point to its own motion.
          type: number
          minimum: 0
    Timings:
      type: object
      additionalProperties: false
      required: [total]
      properties:
        total:
          description: Solve time, milliseconds.
          type: number
          minimum: 0
    MultiFrameRequest:
      type: object
      additionalProperties: false
      required: [frames]
      properties:
        frames:
          description: |
            frames[f][p] = [x, y]: at least 2 frames of the same points (at most max points per frame, max
            frames x points in all). frames[f][p] is null where track p is not seen in frame f; a track
            seen in fewer than 2 frames is short: left out of the solve, labelled -1 and counted in
            `short_tracks`.
            Only fused-lsa and pairwise take tracks with null entries (fused-lsa is used when `method` is
            omitted); every other method needs complete trajectories: with any null entry it answers 422
            invalid_input at the path of the first null entry (frames[f][p], frame by frame), naming the
            method and how many trajectories are incomplete.
          type: array
          items: {$ref: '#/components/schemas/TrackFrame'}
          minItems: 2
        motions:
          description: The number of motions; omitted, it is estimated in 1..=max_motions.
          type: integer
          minimum: 1
          maximum: 5
        method:
          $ref: '#/components/schemas/MultiFrameMethod'
        options:
          $ref: '#/components/schemas/MultiFrameOptions'
        image_size:
          description: "[w, h] of the frames, for the SVG picture (Accept image/svg+xml); without it the picture frames the points' bounding box."
          $ref: '#/components/schemas/ImageSize'
    MultiFrameMethod:
      description: |
        Segmentation method: the perspective alternation (Sturm-Triggs depths, then subspace segmentation
        of the depth-scaled measurements) initialised from unit depths (depthinit-*), from the affine
        segmentation (seginit-*), or from the shape-interaction segmentation of the affine trajectories
        with the alternation kept only while it lowers the rank-4 residual (siminit-lsa: 1.47 % on
        Hopkins155 against seginit-lsa's 2.89 %, at about half its cost, but worse than seginit-lsa on
        Hopkins12 and KT3DMoSeg windows); or the affine
        baselines gpca and lsa; or pairwise, for tracks with
        missing entries: the two-view solver over frame pairs (tracks seen in both frames), the
        co-membership of every two tracks averaged over the pairs where both are seen, then spectral
        clustering. pairwise needs `motions` (422 at path `motions` otherwise), returns no cameras, no
        depths and no rank4_residual, and its fundamental matrices are 8-point fits to each motion's
        tracks seen in frame 0 and frame f. fused-lsa, the default, for complete tracks and tracks with
        missing entries: every missing
        entry filled from the displacement of the track's image neighbours (observed entries kept),
        seginit-lsa on the filled tracks (for each candidate n when `motions` is omitted), then the LSA
        affinity of the depth-scaled tracks times the pairwise affinity and times a preference affinity
        (in every frame pair, the cosine of two tracks' soft preferences among 256 F hypotheses fitted
        to image neighbourhoods, averaged over the pairs where both are seen), clustered spectrally
        (the LSA factor under two sets of depths, the segmentation of lower rank-4 residual kept; with
        3 motions or more, then merge-and-split moves kept where the epipolar score falls and the
        motions stay as distinct); above 2000 tracks all this runs on a seeded sample of 1000 of them
        (options.seed) and every other track goes to the motion whose F's, fitted to its sampled tracks
        in the frame pairs where the track is seen, explain it best (model_selection is the sample's);
        cameras,
        fundamental matrices, rank4_residual and depths are those of the filled tracks (a missing
        entry's depth is that of its filled point). fused-lsa is the most accurate method on every
        set measured (Hopkins155 0.34 %, Hopkins12 0.23 %, KT3DMoSeg complete windows 2.65 %, KT3DMoSeg
        with missing entries 5.74 %, n given, solver seed 0; BENCHMARKS.md), at 3-5 times the cost of seginit-lsa (about
        1 s per Hopkins155 sequence on one core); ask for seginit-lsa or lsa when speed matters more. Omitted:
        fused-lsa.
      type: string
      enum: [depthinit-lsa, depthinit-gpca, seginit-lsa, seginit-gpca, siminit-lsa, lsa, gpca, pairwise, fused-lsa]
    MultiFrameOptions:
      type: object
      additionalProperties: false
      properties:
        max_iterations:
          description: Alternation rounds at most.
          type: integer
          minimum: 0
          maximum: 100
          default: 20
        return_depths:
          description: Return the projective depths (frames x points).
          type: boolean
          default: false
        max_motions:
          description: Largest number of motions tried when `motions` is omitted.
          type: integer
          minimum: 1
          maximum: 5
          default: 4
        seed:
          description: Seed of the solver's random choices.
          type: integer
          minimum: 0
          default: 0
        reject_outliers:
          description: |
            Label -1 the trajectories that no motion explains (a tracker that jumped to another
            feature). After the segmentation, a trajectory's error under a motion is its RMS reprojection
            error (pixels) over the frames where it is seen; a motion's scale is the median error of its
            trajectories (at least 0.25 px); a trajectory is an outlier when, under every motion, its error
            exceeds 4 times the scale and the median plus 5 robust deviations (1.4826 x the median
            absolute deviation of the motion's errors; real errors are heavy-tailed). Each motion is refitted without its outliers (first to its better
            half), alternating until they settle. With missing entries (whose factorisation saw
            filled-in entries) the error is instead the RMS Sampson distance, over the frame pairs where
            the trajectory is seen, to the motion's F of that pair (8-point fit to its trajectories seen
            in both frames, refitted to the better half): observed entries only. Off by default: it
            flags a few per cent of the clean trajectories of Hopkins155 and KT3DMoSeg
            (BENCHMARKS.md). Not with method pairwise (422 at options.reject_outliers).
          type: boolean
          default: false
    MultiFrameResponse:
      type: object
      additionalProperties: false
      required: [motions, labels, method, iterations, converged, motions_detail, model_selection, timings_ms]
      properties:
        motions:
          type: integer
          minimum: 1
          maximum: 5
        labels:
          description: Motion of each point, 0..n-1 by first appearance; -1 for an outlier (options.reject_outliers)
            or a short track.
          type: array
          items: {type: integer, minimum: -1, maximum: 4}
        short_tracks:
          description: Tracks seen in fewer than 2 frames, left out of the solve and labelled -1; only when
            there are some.
          type: integer
          minimum: 1
        method:
          $ref: '#/components/schemas/MultiFrameMethod'
        outliers:
          $ref: '#/components/schemas/TrackOutliers'
        iterations:
          description: Alternation rounds run (0 for the affine baselines).
          type: integer
          minimum: 0
        converged:
          description: True when the labels stopped changing (siminit-lsa also when the next round would
            not have lowered the rank-4 residual).
          type: boolean
        motions_detail:
          description: Per motion, in label order.
          type: array
          items: {$ref: '#/components/schemas/MotionDetail'}
          minItems: 1
          maxItems: 5
        depths:
          description: Projective depths, frames x points (each motion in its own gauge), null for a short
            track; only when options.return_depths.
          type: array
          items:
            type: array
            items: {type: [number, "null"]}
        model_selection:
          $ref: '#/components/schemas/MultiFrameModelSelection'
        timings_ms:
          $ref: '#/components/schemas/Timings'
    TrackOutliers:
      description: What outlier rejection did (only with options.reject_outliers).
      type: object
      additionalProperties: false
      required: [count, thresholds_px]
      properties:
        count:
          description: Trajectories labelled -1.
          type: integer
          minimum: 0
        thresholds_px:
          description: Per motion, in label order, the error (pixels; RMS reprojection error, or with missing entries RMS Sampson distance over frame pairs) above which a trajectory does not fit it (the larger of 4 x the motion's median, at least 1 px, and the median plus 5 robust deviations); an outlier fits none.
          type: array
          items: {type: number, minimum: 0}
          maxItems: 5
    MotionDetail:
      description: One motion's projective reconstruction, pixels.
      type: object
      additionalProperties: false
      required: [points, cameras, fundamental_matrices]
      properties:
        points:
          description: Points labelled with this motion (outliers not counted).
          type: integer
          minimum: 0
        cameras:
          description: "One 3x4 camera per frame: depth (x, y, 1)^T = P_f X, in one projective frame per motion (empty for pairwise)."
          type: array
          items: {$ref: '#/components/schemas/Matrix3x4'}
        fundamental_matrices:
          description: "F from frame 0 to frame f, f = 1..F-1: x_f^T F x_0 = 0, unit norm, largest entry positive; all zeros when the motion's cameras do not determine it (e.g. a motion of very few points)."
          type: array
          items: {$ref: '#/components/schemas/Matrix3'}
        rank4_residual:
          description: Relative rank-4 residual of the motion's balanced depth-scaled measurement matrix (omitted for pairwise).
          type: number
          minimum: 0
    Matrix3x4:
      description: A 3x4 matrix as three rows.
      type: array
      items:
        type: array
        items: {type: number}
        minItems: 4
        maxItems: 4
      minItems: 3
      maxItems: 3
    MultiFrameModelSelection:
      type: object
      additionalProperties: false
      required: [estimated, criterion, scores]
      properties:
        estimated:
          description: True when the number of motions was estimated rather than given.
          type: boolean
        criterion:
          description: >-
            Which rule decided n - given; exact (a candidate fitted exactly, which ends the search);
            separation (fused-lsa, the candidate of largest separation among those whose unique_support is
            at least 0.5); more_motions (fused-lsa, past that candidate, the largest one whose unique_support
            is at least 0.5 and whose residual is lower by 2x per extra motion: a missed motion merges two
            bodies, which costs more than a spare one); no_distinct_motions (fused-lsa, no candidate of 2 or
            more motions has unique_support 0.5, so 1); epipolar (fused-lsa, more motions than those rules
            chose, the lowest epipolar_score among that choice and the larger candidates); residual_drop
            (the other methods, the candidate after the largest residual drop of at least 2x, else 1).
          type: string
          enum: [given, exact, separation, more_motions, no_distinct_motions, epipolar, residual_drop]
        margin:
          description: fused-lsa - how much lower the chosen candidate's epipolar_score is than the next lowest among those it was compared with (the split rules' choice and the larger candidates) - the larger, the surer; absent when fewer than two finite scores were compared.
          type: number
          minimum: 0
        scores:
          description: >-
            Per candidate n (when estimated): the RMS relative rank-4 residual of its segmentation (for
            fused-lsa, the lower of its seginit-lsa step's and its answer's), and for fused-lsa (n >= 2) how its fused affinity
            splits; criterion says which rule chose among them.
          type: array
          items:
            type: object
            additionalProperties: false
            required: [motions, residual]
            properties:
              motions: {type: integer, minimum: 1, maximum: 5}
              residual: {type: number, minimum: 0}
              eigenvalues:
                description: The n-th and (n+1)-th largest eigenvalues of the normalised fused affinity (fused-lsa, n >= 2).
                type: array
                minItems: 2
                maxItems: 2
                items: {type: number}
              separation:
                description: (1 - eigenvalues[1]) / (1 - eigenvalues[0]), large when the affinity has n clean groups (fused-lsa, n >= 2).
                type: number
                minimum: 0
              unique_support:
                description: The smallest, over the motions, fraction of a motion's tracks that every other motion rejects by its epipolar error (fused-lsa, n >= 2).
                type: number
                minimum: 0
                maximum: 1
              epipolar_score:
                description: fused-lsa - the epipolar energy of the candidate's labels over 4 wide frame pairs (per pair and motion a robust F of its tracks seen in both frames, each track costing min(d^2 / sigma^2, 9) + 2 ln sigma at the motion's robust noise level) plus 16 fundamental matrices' model cost per motion (4 per pair against the pairs' mean, 7 ln 4N each); a motion with fewer than 8 tracks seen in both frames of a pair has no F there, and those tracks cost 9 + 2 ln sigma each at the noise level of the pair's largest fitted motion; absent when no motion of some pair has an F.
                type: number
    Status:
      type: object
      additionalProperties: false
      required: [status]
      properties:
        status: {type: string, enum: [ok, ready]}
    ErrorCode:
      description: |
        Stable error codes and their statuses: malformed_json 400, unauthorized 401, not_found 404,
        method_not_allowed 405, not_acceptable 406, request_timeout 408, payload_too_large 413, too_costly 413,
        unsupported_media_type 415, invalid_input 422, too_few_points 422, degenerate_input 422, internal 500,
        overloaded 503 (with Retry-After), deadline_exceeded 504.
      type: string
      enum: [malformed_json, unauthorized, not_found, method_not_allowed, not_acceptable, request_timeout, payload_too_large,
             too_costly, unsupported_media_type, invalid_input, too_few_points, degenerate_input, internal, overloaded,
             deadline_exceeded]
    Error:
      type: object
      additionalProperties: false
      required: [error]
      properties:
        error:
          type: object
          additionalProperties: false
          required: [code, message]
          properties:
            code: {$ref: '#/components/schemas/ErrorCode'}
            message:
              description: What was wrong, for a human.
              type: string
            path:
              description: Where in the request, e.g. `x2[17][0]`, when it applies.
              type: string
  headers:
    RetryAfter:
      description: Seconds to wait before retrying.
      schema: {type: integer, minimum: 1}
  responses:
    MalformedJson:
      description: The body is not syntactically valid JSON (code malformed_json).
      content:
        application/json:
          schema: {$ref: '#/components/schemas/Error'}
          example: {"error": {"code": "malformed_json", "message": "malformed JSON: EOF while parsing an object at line 1 column 11"}}
    Unauthorized:
      description: An API token is configured and the request lacks it or has a wrong one (code unauthorized).
      content:
        application/json:
          schema: {$ref: '#/components/schemas/Error'}
          example: {"error": {"code": "unauthorized", "message": "this endpoint needs an Authorization: Bearer <token> header"}}
    NotFound:
      description: No such route (code not_found).
      content:
        application/json:
          schema: {$ref: '#/components/schemas/Error'}
          example: {"error": {"code": "not_found", "message": "no such route; see GET /openapi.yaml"}}
    MethodNotAllowed:
      description: The route exists but not for this method (code method_not_allowed); the Allow header lists the methods.
      content:
        application/json:
          schema: {$ref: '#/components/schemas/Error'}
          example: {"error": {"code": "method_not_allowed", "message": "method not allowed"}}
    NotAcceptable:
      description: The Accept header admits neither application/json nor image/svg+xml (code not_acceptable).
      content:
        application/json:
          schema: {$ref: '#/components/schemas/Error'}
          example: {"error": {"code": "not_acceptable", "message": "responses are application/json or image/svg+xml; the Accept header excludes both"}}
    RequestTimeout:
      description: The request body did not arrive within the body timeout (code request_timeout); the connection is closed.
      content:
        application/json:
          schema: {$ref: '#/components/schemas/Error'}
          example: {"error": {"code": "request_timeout", "message": "the request body did not arrive within 30000 ms"}}
    PayloadTooLarge:
      description: |
        The body exceeds the byte limit, or the request has more points (or frames x points) than the limits
        (code payload_too_large); or the request's estimated peak memory, from its dimensions and options, is
        over the per-request memory budget (`--max-request-memory-mb`, default 256 MiB; code too_costly): the
        message names the dimension to reduce (frames, points or `options.max_hypotheses`) and the most of it
        that fits. With the default budget: a multi-frame request of 100 points fits up to about 8 700-9 700
        frames with `motions` given (by the body's size), 20 frames fit up to 5 000 points; a two-view request
        of 100 000 points fits up to about 125 hypotheses, one of 20 000 points up to about 775.
      content:
        application/json:
          schema: {$ref: '#/components/schemas/Error'}
          examples:
            payload_too_large:
              value: {"error": {"code": "payload_too_large", "message": "payload too large"}}
            too_costly:
              value: {"error": {"code": "too_costly", "message": "this request needs about 518 MiB, over the per-request memory budget of 256 MiB: reduce the frames: at most 9426 frames of 100 points fit"}}
    UnsupportedMediaType:
      description: The content type is not application/json (code unsupported_media_type).
      content:
        application/json:
          schema: {$ref: '#/components/schemas/Error'}
          example: {"error": {"code": "unsupported_media_type", "message": "content type must be application/json, got \"text/plain\""}}
    Unprocessable:
      description: |
        Well-formed JSON that cannot be solved: invalid_input (wrong shapes or types, lengths differ,
        non-finite numbers, unknown fields, motions out of range, image sizes not positive), too_few_points (the message says how many
        the requested or maximum number of motions needs), degenerate_input (identical or collinear points).
      content:
        application/json:
          schema: {$ref: '#/components/schemas/Error'}
          examples:
            invalid_input:
              value: {"error": {"code": "invalid_input", "message": "x1 has 2 points but x2 has 1", "path": "x2"}}
            too_few_points:
              value: {"error": {"code": "too_few_points", "message": "2 motion(s) need at least 35 points, got 12", "path": "x1"}}
            degenerate_input:
              value: {"error": {"code": "degenerate_input", "message": "the points are degenerate"}}
    Internal:
      description: A bug (code internal); it must never happen.
      content:
        application/json:
          schema: {$ref: '#/components/schemas/Error'}
          example: {"error": {"code": "internal", "message": "the solve failed unexpectedly"}}
    Overloaded:
      description: The solve queue is full, or the bodies of the admitted solves fill the memory set aside for them (`--max-held-body-mb`) (code overloaded); retry after the Retry-After seconds.
      headers:
        Retry-After: {$ref: '#/components/headers/RetryAfter'}
      content:
        application/json:
          schema: {$ref: '#/components/schemas/Error'}
          example: {"error": {"code": "overloaded", "message": "the solve queue is full; retry later"}}
    DeadlineExceeded:
      description: The solve did not finish within the compute deadline, counted from admission to the queue (code deadline_exceeded).
      content:
        application/json:
          schema: {$ref: '#/components/schemas/Error'}
          example: {"error": {"code": "deadline_exceeded", "message": "the compute deadline passed before the solve finished"}}
