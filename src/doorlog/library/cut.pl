% library(cut) for doorlog: load with  :- use_module(library(cut)).
%
% ProbLog's soft cut over indexed clauses.  Write the alternatives as clauses
% whose first argument is an index,
%
%     rule(1, a, b).
%     rule(2, a, c).
%
% and call them without it: cut(rule(A, B)) proves the alternative of the
% lowest index that succeeds for the call's arguments (here A = a, B = b), and
% only that one; cut(Call, Index) also gives its index.  The order is the
% indices', not the file's.  An alternative counts as succeeding in the
% worlds where it does, so over probabilistic alternatives cut/1 takes the
% first one true in each world.

cut(Call) :- cut(Call, _).

cut(Call, Index) :-
    Call =.. [Name|Args],
    Indexed =.. [Name, Index|Args],
    all(Index, clause(Indexed, _), Indices),
    sort(Indices, Ordered),
    cut_first(Ordered, Index, Indexed).

% cut_first(+Indices, ?Index, +Indexed): Indexed for the first of Indices with
% which it succeeds.
cut_first([Index|_], Index, Indexed) :- call(Indexed).
cut_first([Tried|Rest], Index, Indexed) :-
    \+ (Tried = Index, call(Indexed)),
    cut_first(Rest, Index, Indexed).
