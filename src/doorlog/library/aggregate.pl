% library(aggregate) for doorlog: load with  :- use_module(library(aggregate)).
%
% ProbLog's aggregate clauses: a head whose last argument is an aggregate term,
%
%     dept_salary(Dept, avg<Salary>) :- person(X), salary(X, Salary), dept(X, Dept).
%
% gives, for each Dept, the average of Salary over the answers of the body.
% The loader rewrites such a clause into a call of aggregate/5 below (see
% doorlog.grounding.clausedb.aggregated); the aggregate functions are sum, avg,
% min, max and count (count<> counts the answers themselves).  Over a
% probabilistic body the result is a distribution, one value per set of answers
% that can hold together, as with findall/3.

% aggregate(+Function, ?Value, ?Group, :Body, ?(Group, Result)): for each group
% of Body's answers (each answer once, as all/3 collects them), Result is
% Function applied to the list of the group's values.
aggregate(Function, Value, Group, Body, (Group, Result)) :-
    all(Group-Value, Body, Pairs),
    enum_groups(Pairs, Group, Values),
    call(Function, Values, Result).

% sum(+Numbers, ?Sum), avg(+Numbers, ?Average), min/2, max/2, count/2.
sum(Numbers, Sum) :- aggregate_sum(Numbers, 0, Sum).
avg(Numbers, Average) :-
    aggregate_sum(Numbers, 0, Sum), length(Numbers, Count), Average is Sum / Count.
min([First|Rest], Min) :- aggregate_least(Rest, First, Min).
max([First|Rest], Max) :- aggregate_greatest(Rest, First, Max).
count(Values, Count) :- length(Values, Count).

aggregate_sum([], Sum, Sum).
aggregate_sum([X|Xs], Acc, Sum) :- Acc1 is Acc + X, aggregate_sum(Xs, Acc1, Sum).

aggregate_least([], Min, Min).
aggregate_least([X|Xs], Acc, Min) :- ( X < Acc -> aggregate_least(Xs, X, Min)
                                     ; aggregate_least(Xs, Acc, Min) ).

aggregate_greatest([], Max, Max).
aggregate_greatest([X|Xs], Acc, Max) :- ( X > Acc -> aggregate_greatest(Xs, X, Max)
                                        ; aggregate_greatest(Xs, Acc, Max) ).
