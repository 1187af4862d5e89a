% detection.pl -- uncertain detections as virtual (likelihood) evidence.
%
% Appended to a learnt door model (door.pl, door_paper.pl, or any theory that
% defines the five features) when its boxes are noisy (doorlog.door.noise).
%
% The detector does not tell us the door's features, only boxes, and the
% noise model turns the boxes into L(c) = P(the true features are c | the
% detected boxes) for each of the 405 feature combinations c (the features
% share box coordinates, so L is a joint distribution, not five).  Used as
% Pearl's virtual evidence, L is a likelihood: the answer we want is
%
%     P(action | boxes) = sum_c P(action, c) L(c) / sum_c P(c) L(c).
%
% The encoding: one probabilistic fact per combination, L(c)::noise(c), and
% the detection holds when the door's features are c and the detector
% "reports" c:
%
%     L(c)::noise(A,W,H,X,Y).        % one fact per combination, per door
%     detected :- aspect_ratio(A), rel_width(W), rel_height(H),
%                 x_pos(X), y_pos(Y), noise(A,W,H,X,Y).
%     evidence(detected).
%
% Why it is exact: in every possible world each feature has exactly one
% value (each feature is an annotated disjunction whose heads sum to 1), so
% exactly one combination c* is true, and detected is true with the
% probability of noise(c*) alone: P(detected | world) = L(c*).  Summing over
% worlds, P(action, detected) = sum_c P(action, c) L(c), which is the formula
% above after conditioning on detected.  The noise facts are independent of
% the theory's choices, so nothing else changes; with no noise L is 1 on the
% detected combination and 0 elsewhere, and the evidence is the ordinary
% one-hot evidence on the five features.
%
% doorlog evaluates this query on one compiled circuit: the model's circuit
% for P(action, action point, features) (the one hard evidence uses),
% composed with the mutually exclusive choice of c and its weight L(c) -- the
% same function as compiling the program above, but without compiling the 405
% noise facts into the model's circuit, which is far costlier for door.pl
% (benchmarks/README.md has the figures).  doorlog.door.soft writes the program above for any door
% (virtual_evidence_program), and the tests check that the engine's exact
% inference on it gives the same numbers.
detected :- aspect_ratio(A), rel_width(W), rel_height(H), x_pos(X), y_pos(Y),
    noise(A, W, H, X, Y).
